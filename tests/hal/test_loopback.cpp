// The in-process loopback bus: delivery, filters, ordering, overflow, time stamps, validation.
#include "tests/cmocka_cxx.hpp"

#include <cstring>

#include "hal/loopback/loopback.hpp"

using namespace hlad::hal;

namespace {

CanFrame make_frame(uint32_t id, uint8_t dlc, uint8_t fill) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<uint8_t>(fill + i);
  return f;
}

void test_loopback_delivers_to_every_other_endpoint_not_the_sender(void**) {
  static LoopbackBus bus;
  CanPort* a = bus.open();
  CanPort* b = bus.open();
  CanPort* c = bus.open();
  assert_non_null(a);
  assert_non_null(b);
  assert_non_null(c);
  const CanFrame tx = make_frame(0x123, 8, 0xA0);
  assert_int_equal(static_cast<int>(a->send(tx)), static_cast<int>(CanStatus::kOk));
  CanFrame rx;
  for (CanPort* p : {b, c}) {
    assert_int_equal(static_cast<int>(p->receive(&rx)), static_cast<int>(CanStatus::kOk));
    assert_int_equal(rx.id, 0x123);
    assert_int_equal(rx.dlc, 8);
    assert_memory_equal(rx.data, tx.data, 8);
    assert_int_equal(static_cast<int>(p->receive(&rx)), static_cast<int>(CanStatus::kEmpty));
  }
  assert_int_equal(static_cast<int>(a->receive(&rx)), static_cast<int>(CanStatus::kEmpty));
  assert_int_equal(a->counters().tx_frames, 1);
  assert_int_equal(b->counters().rx_frames, 1);
  assert_int_equal(c->counters().rx_frames, 1);
  assert_int_equal(bus.frames_on_bus(), 1);
  assert_int_equal(static_cast<int>(a->bus_state()), static_cast<int>(BusState::kErrorActive));
}

void test_loopback_open_refuses_beyond_capacity(void**) {
  static BasicLoopbackBus<3, 4> bus;
  assert_non_null(bus.open());
  assert_non_null(bus.open());
  assert_non_null(bus.open());
  assert_null(bus.open());
}

void test_loopback_filters_accept_by_mask_and_count_rejections(void**) {
  static LoopbackBus bus;
  CanPort* tx = bus.open();
  CanPort* rx = bus.open();
  // 0x100..0x10F by mask, plus exactly 0x321.
  const CanFilter filters[] = {{0x100, 0x7F0}, {0x321, 0x7FF}};
  assert_int_equal(static_cast<int>(rx->set_filters(filters, 2)), static_cast<int>(CanStatus::kOk));
  const uint32_t ids[] = {0x100, 0x10F, 0x110, 0x0FF, 0x321, 0x320, 0x521};
  const bool accepted[] = {true, true, false, false, true, false, false};
  for (uint32_t id : ids) assert_int_equal(static_cast<int>(tx->send(make_frame(id, 1, 0))), 0);
  CanFrame f;
  int got = 0;
  for (int i = 0; i < 7; ++i) {
    if (!accepted[i]) continue;
    assert_int_equal(static_cast<int>(rx->receive(&f)), static_cast<int>(CanStatus::kOk));
    assert_int_equal(f.id, ids[i]);
    ++got;
  }
  assert_int_equal(static_cast<int>(rx->receive(&f)), static_cast<int>(CanStatus::kEmpty));
  assert_int_equal(got, 3);
  assert_int_equal(rx->counters().rx_filtered, 4);
  assert_int_equal(rx->counters().rx_frames, 3);
  // Clearing the filters accepts everything again.
  assert_int_equal(static_cast<int>(rx->set_filters(nullptr, 0)), 0);
  assert_int_equal(static_cast<int>(tx->send(make_frame(0x7FF, 0, 0))), 0);
  assert_int_equal(static_cast<int>(rx->receive(&f)), 0);
  assert_int_equal(f.id, 0x7FF);
}

void test_loopback_set_filters_rejects_bad_arguments(void**) {
  static LoopbackBus bus;
  CanPort* p = bus.open();
  CanFilter many[kCanMaxFilters + 1] = {};
  assert_int_equal(static_cast<int>(p->set_filters(many, kCanMaxFilters + 1)),
                   static_cast<int>(CanStatus::kInvalid));
  assert_int_equal(static_cast<int>(p->set_filters(many, -1)), static_cast<int>(CanStatus::kInvalid));
  assert_int_equal(static_cast<int>(p->set_filters(nullptr, 1)), static_cast<int>(CanStatus::kInvalid));
  assert_int_equal(static_cast<int>(p->set_filters(many, kCanMaxFilters)), static_cast<int>(CanStatus::kOk));
}

void test_loopback_preserves_send_order_across_senders(void**) {
  static LoopbackBus bus;
  CanPort* a = bus.open();
  CanPort* b = bus.open();
  CanPort* sink = bus.open();
  // Interleaved senders: the sink sees exactly the global send order.
  const uint32_t order[] = {0x10, 0x20, 0x11, 0x21, 0x22, 0x12};
  for (uint32_t id : order) {
    CanPort* from = (id & 0x20U) != 0U ? b : a;
    assert_int_equal(static_cast<int>(from->send(make_frame(id, 2, static_cast<uint8_t>(id)))), 0);
  }
  CanFrame f;
  for (uint32_t id : order) {
    assert_int_equal(static_cast<int>(sink->receive(&f)), 0);
    assert_int_equal(f.id, id);
    assert_int_equal(f.data[0], id);
  }
  // a saw b's three frames in order, b saw a's three.
  const uint32_t at_a[] = {0x20, 0x21, 0x22};
  for (uint32_t id : at_a) {
    assert_int_equal(static_cast<int>(a->receive(&f)), 0);
    assert_int_equal(f.id, id);
  }
  assert_int_equal(static_cast<int>(a->receive(&f)), static_cast<int>(CanStatus::kEmpty));
}

void test_loopback_full_ring_drops_newest_and_counts_overflow(void**) {
  static BasicLoopbackBus<2, 4> bus;
  CanPort* tx = bus.open();
  CanPort* rx = bus.open();
  for (uint32_t i = 0; i < 7; ++i) assert_int_equal(static_cast<int>(tx->send(make_frame(i, 0, 0))), 0);
  assert_int_equal(rx->counters().rx_overflows, 3);
  assert_int_equal(rx->counters().rx_frames, 4);
  CanFrame f;
  for (uint32_t i = 0; i < 4; ++i) {  // the four oldest survive, in order
    assert_int_equal(static_cast<int>(rx->receive(&f)), 0);
    assert_int_equal(f.id, i);
  }
  assert_int_equal(static_cast<int>(rx->receive(&f)), static_cast<int>(CanStatus::kEmpty));
  // After draining, the ring wraps around and works again.
  for (uint32_t i = 10; i < 14; ++i) assert_int_equal(static_cast<int>(tx->send(make_frame(i, 0, 0))), 0);
  for (uint32_t i = 10; i < 14; ++i) {
    assert_int_equal(static_cast<int>(rx->receive(&f)), 0);
    assert_int_equal(f.id, i);
  }
  assert_int_equal(rx->counters().rx_overflows, 3);
  printf("loopback: 7 frames into a 4-deep ring -> %u delivered, %u overflows counted\n", 4U, 3U);
}

void test_loopback_stamps_frames_with_the_bus_time(void**) {
  static LoopbackBus bus;
  CanPort* tx = bus.open();
  CanPort* rx = bus.open();
  bus.set_time_us(10000);
  CanFrame f = make_frame(0x50, 1, 0);
  f.timestamp_us = 999;  // whatever the sender puts there is replaced by the bus time
  assert_int_equal(static_cast<int>(tx->send(f)), 0);
  bus.set_time_us(20000);
  assert_int_equal(static_cast<int>(tx->send(f)), 0);
  assert_int_equal(bus.time_us(), 20000);
  CanFrame r;
  assert_int_equal(static_cast<int>(rx->receive(&r)), 0);
  assert_int_equal(r.timestamp_us, 10000);
  assert_int_equal(static_cast<int>(rx->receive(&r)), 0);
  assert_int_equal(r.timestamp_us, 20000);
}

void test_loopback_rejects_bad_dlc_and_extended_ids(void**) {
  static LoopbackBus bus;
  CanPort* tx = bus.open();
  CanPort* rx = bus.open();
  CanFrame f = make_frame(0x7FF, 8, 0);
  assert_int_equal(static_cast<int>(tx->send(f)), static_cast<int>(CanStatus::kOk));
  f.dlc = 9;
  assert_int_equal(static_cast<int>(tx->send(f)), static_cast<int>(CanStatus::kInvalid));
  f.dlc = 0;
  f.id = 0x800;
  assert_int_equal(static_cast<int>(tx->send(f)), static_cast<int>(CanStatus::kInvalid));
  f.id = 0x1FFFFFFF;
  assert_int_equal(static_cast<int>(tx->send(f)), static_cast<int>(CanStatus::kInvalid));
  assert_int_equal(tx->counters().tx_frames, 1);
  assert_int_equal(rx->counters().rx_frames, 1);
  assert_int_equal(static_cast<int>(rx->receive(nullptr)), static_cast<int>(CanStatus::kInvalid));
}

}  // namespace

int main() {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_loopback_delivers_to_every_other_endpoint_not_the_sender),
      cmocka_unit_test(test_loopback_open_refuses_beyond_capacity),
      cmocka_unit_test(test_loopback_filters_accept_by_mask_and_count_rejections),
      cmocka_unit_test(test_loopback_set_filters_rejects_bad_arguments),
      cmocka_unit_test(test_loopback_preserves_send_order_across_senders),
      cmocka_unit_test(test_loopback_full_ring_drops_newest_and_counts_overflow),
      cmocka_unit_test(test_loopback_stamps_frames_with_the_bus_time),
      cmocka_unit_test(test_loopback_rejects_bad_dlc_and_extended_ids),
  };
  return cmocka_run_group_tests(tests, nullptr, nullptr);
}
