#include "hal/socketcan/socketcan.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace hlad::hal {

namespace {

static_assert(sizeof(ifreq::ifr_name) == IFNAMSIZ, "IFNAMSIZ");
static_assert(IFNAMSIZ == 16, "ifname_ buffer");

// Bound on error frames consumed in one receive() before it reports kEmpty.
constexpr int kMaxErrorFramesPerReceive = 64;
constexpr canid_t kStdDataOnly = CAN_EFF_FLAG | CAN_RTR_FLAG;

CanStatus fail(char* err, size_t n, CanStatus status, const char* fmt, const char* a, const char* b) {
  if (err != nullptr && n > 0) (void)std::snprintf(err, n, fmt, a, b);
  return status;
}

}  // namespace

SocketCanPort::~SocketCanPort() {
  close();
}

void SocketCanPort::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

CanStatus SocketCanPort::open(const char* ifname, char* err, size_t n) {
  close();
  state_ = BusState::kErrorActive;
  counters_ = CanCounters{};
  if (ifname == nullptr || ifname[0] == '\0' || std::strlen(ifname) >= IFNAMSIZ) {
    return fail(err, n, CanStatus::kInvalid, "%s%s: not a valid interface name (1..15 chars)",
                ifname == nullptr ? "(null)" : ifname, "");
  }
  const int s = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT) {
      return fail(err, n, CanStatus::kIoError, "this kernel has no CAN support (socket(AF_CAN) failed: %s)%s",
                  std::strerror(e), "");
    }
    return fail(err, n, CanStatus::kIoError, "socket(AF_CAN) failed: %s%s", std::strerror(e), "");
  }
  ifreq ifr;
  std::memset(&ifr, 0, sizeof ifr);
  std::memcpy(ifr.ifr_name, ifname, std::strlen(ifname));  // length checked above
  if (::ioctl(s, SIOCGIFINDEX, &ifr) < 0) {
    ::close(s);
    return fail(err, n, CanStatus::kIoError, "%s: no such CAN interface (ip link add dev %s type vcan)",
                ifname, ifname);
  }
  const int ifindex = ifr.ifr_ifindex;
  if (::ioctl(s, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    ::close(s);
    return fail(err, n, CanStatus::kIoError, "%s: not a CAN interface%s", ifname, "");
  }
  if (::ioctl(s, SIOCGIFFLAGS, &ifr) < 0 || (ifr.ifr_flags & IFF_UP) == 0) {
    ::close(s);
    return fail(err, n, CanStatus::kIoError, "%s: CAN interface is down (ip link set up %s)", ifname, ifname);
  }
  // Every class of error frame; they are consumed in receive().
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  const int on = 1;
  if (::setsockopt(s, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0 ||
      ::setsockopt(s, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0 ||
      ::setsockopt(s, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0) {
    const int e = errno;
    ::close(s);
    return fail(err, n, CanStatus::kIoError, "%s: setsockopt failed: %s", ifname, std::strerror(e));
  }
  sockaddr_can addr;
  std::memset(&addr, 0, sizeof addr);
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    const int e = errno;
    ::close(s);
    return fail(err, n, CanStatus::kIoError, "%s: bind failed: %s", ifname, std::strerror(e));
  }
  fd_ = s;
  std::memcpy(ifname_, ifname, std::strlen(ifname) + 1);
  const CanStatus st = set_filters(nullptr, 0);
  if (st != CanStatus::kOk) {
    close();
    return fail(err, n, st, "%s: setting the default CAN_RAW_FILTER failed%s", ifname, "");
  }
  if (err != nullptr && n > 0) err[0] = '\0';
  return CanStatus::kOk;
}

CanStatus SocketCanPort::set_filters(const CanFilter* filters, int count) {
  if (count < 0 || count > kCanMaxFilters || (count > 0 && filters == nullptr)) {
    return CanStatus::kInvalid;
  }
  if (fd_ < 0) return CanStatus::kIoError;
  can_filter k[kCanMaxFilters];
  int used = 0;
  if (count == 0) {  // accept every standard data frame
    k[0].can_id = 0;
    k[0].can_mask = kStdDataOnly;
    used = 1;
  }
  for (int i = 0; i < count; ++i) {
    if ((filters[i].id & ~kCanStdIdMask) != 0U || (filters[i].mask & ~kCanStdIdMask) != 0U) {
      return CanStatus::kInvalid;
    }
    k[i].can_id = filters[i].id;
    k[i].can_mask = filters[i].mask | kStdDataOnly;
    ++used;
  }
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, k,
                   static_cast<socklen_t>(sizeof(can_filter) * static_cast<size_t>(used))) < 0) {
    return CanStatus::kIoError;
  }
  return CanStatus::kOk;
}

CanStatus SocketCanPort::send(const CanFrame& frame) {
  if (frame.dlc > kCanMaxDlc || (frame.id & ~kCanStdIdMask) != 0U) return CanStatus::kInvalid;
  if (fd_ < 0) return CanStatus::kIoError;
  can_frame f;
  std::memset(&f, 0, sizeof f);
  f.can_id = frame.id;
  f.can_dlc = frame.dlc;
  std::memcpy(f.data, frame.data, frame.dlc);
  const ssize_t w = ::write(fd_, &f, sizeof f);
  if (w == static_cast<ssize_t>(sizeof f)) {
    ++counters_.tx_frames;
    return CanStatus::kOk;
  }
  const int e = w < 0 ? errno : EIO;
  ++counters_.tx_dropped;
  if (e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS) return CanStatus::kFull;  // TX queue full
  if (state_ == BusState::kBusOff) return CanStatus::kBusOff;
  return CanStatus::kIoError;  // ENETDOWN (interface went down) and the like
}

void SocketCanPort::on_error_frame(uint32_t can_id, const uint8_t* data) {
  ++counters_.bus_errors;
  if ((can_id & CAN_ERR_BUSOFF) != 0U) {
    state_ = BusState::kBusOff;
  } else if ((can_id & CAN_ERR_RESTARTED) != 0U) {
    state_ = BusState::kErrorActive;
  } else if ((can_id & CAN_ERR_CRTL) != 0U) {
    if ((data[1] & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0U) {
      state_ = BusState::kErrorPassive;
    } else if ((data[1] & CAN_ERR_CRTL_ACTIVE) != 0U) {
      state_ = BusState::kErrorActive;
    }
  }
}

CanStatus SocketCanPort::receive(CanFrame* frame) {
  if (frame == nullptr) return CanStatus::kInvalid;
  if (fd_ < 0) return CanStatus::kIoError;
  for (int n = 0; n < kMaxErrorFramesPerReceive; ++n) {
    can_frame f;
    iovec iov{&f, sizeof f};
    alignas(cmsghdr) unsigned char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(uint32_t))];
    msghdr msg;
    std::memset(&msg, 0, sizeof msg);
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t r = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (r < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return CanStatus::kEmpty;
      if (errno == EINTR) continue;
      return CanStatus::kIoError;
    }
    if (r != static_cast<ssize_t>(sizeof f)) return CanStatus::kIoError;  // CAN FD frame? not ours
    uint64_t stamp_us = 0;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) continue;
      if (c->cmsg_type == SO_TIMESTAMP) {
        timeval tv;
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        stamp_us = static_cast<uint64_t>(tv.tv_sec) * 1000000U + static_cast<uint64_t>(tv.tv_usec);
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        uint32_t drops = 0;  // the kernel's running count of frames this socket lost
        std::memcpy(&drops, CMSG_DATA(c), sizeof drops);
        counters_.rx_overflows = drops;
      }
    }
    if ((f.can_id & CAN_ERR_FLAG) != 0U) {
      on_error_frame(f.can_id & CAN_ERR_MASK, f.data);
      continue;
    }
    if ((f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) != 0U) {  // the kernel filter admits none
      ++counters_.rx_filtered;
      continue;
    }
    frame->id = f.can_id & CAN_SFF_MASK;
    frame->dlc = f.can_dlc > kCanMaxDlc ? kCanMaxDlc : f.can_dlc;
    std::memcpy(frame->data, f.data, kCanMaxDlc);
    frame->timestamp_us = stamp_us;
    ++counters_.rx_frames;
    return CanStatus::kOk;
  }
  return CanStatus::kEmpty;
}

}  // namespace hlad::hal
