/* insncount: exact guest instruction counts of marked code regions under qemu-system-arm.
 *
 *   -plugin libinsncount.so,region=NAME:BEGIN:END[,region=...][,out=FILE]
 *
 * BEGIN and END are the addresses of two marker functions (arm-none-eabi-nm; the Thumb bit is
 * ignored). Every executed instruction bumps one inline counter; executing the instruction at
 * BEGIN snapshots it for that region, executing the one at END records counter - snapshot.
 * Regions are independent, so they may nest (a solve inside a cycle). One vCPU (Cortex-M).
 * Output (FILE, else qemu_plugin_outs, which needs -d plugin): one line NAME[i]=N per pass of
 * each region in order, then total_insns=N. Under -icount shift=0 the counts repeat exactly.
 *
 * profile=FILE: also records, for the instructions executed inside the first region, the
 * translation blocks they belong to: lines "tb PC INSNS EXECS" (tools/insn_profile.py maps them
 * to functions). Costs one callback per executed block, so use it for diagnosis only. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_min.h"

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_API_VERSION;

#define MAX_REGIONS 8
#define MAX_PASSES 8192

struct region {
  char name[32];
  uint64_t begin_pc, end_pc;
  uint64_t snap;
  int inside;
  size_t n;
  uint64_t* counts; /* MAX_PASSES, allocated at install */
  uint64_t dropped; /* passes beyond MAX_PASSES */
};

static uint64_t total; /* bumped inline for every executed instruction */

/* Profile of the first region: one record per translated block (a re-translated block gets a
 * second record; the tool sums them by PC). */
struct tb_rec {
  uint64_t pc;
  uint64_t n_insns;
  uint64_t execs;
  struct tb_rec* next;
};
static const char* profile_path;
static struct tb_rec* tb_list;
static struct region regions[MAX_REGIONS];
static size_t n_regions;
static const char* out_path;

static void on_begin(unsigned int vcpu, void* u) {
  struct region* r = u;
  (void)vcpu;
  r->snap = total;
  r->inside = 1;
}

static void on_end(unsigned int vcpu, void* u) {
  struct region* r = u;
  (void)vcpu;
  if (!r->inside) return;
  if (r->n < MAX_PASSES)
    r->counts[r->n++] = total - r->snap;
  else
    r->dropped++;
  r->inside = 0;
}

static void on_tb_exec(unsigned int vcpu, void* u) {
  struct tb_rec* r = u;
  (void)vcpu;
  if (regions[0].inside) r->execs++;
}

static void tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb* tb) {
  (void)id;
  size_t n = qemu_plugin_tb_n_insns(tb);
  if (profile_path && n > 0) {
    struct tb_rec* r = calloc(1, sizeof *r);
    if (r) {
      r->pc = qemu_plugin_insn_vaddr(qemu_plugin_tb_get_insn(tb, 0));
      r->n_insns = n;
      r->next = tb_list;
      tb_list = r;
      qemu_plugin_register_vcpu_tb_exec_cb(tb, on_tb_exec, QEMU_PLUGIN_CB_NO_REGS, r);
    }
  }
  for (size_t i = 0; i < n; i++) {
    struct qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
    uint64_t pc = qemu_plugin_insn_vaddr(insn);
    qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &total, 1);
    for (size_t k = 0; k < n_regions; k++) {
      /* Whether QEMU runs the callback before or after this instruction's inline add, the
       * difference is the same: BEGIN's first instruction up to the one before END's. */
      if (pc == regions[k].begin_pc)
        qemu_plugin_register_vcpu_insn_exec_cb(insn, on_begin, QEMU_PLUGIN_CB_NO_REGS, &regions[k]);
      if (pc == regions[k].end_pc)
        qemu_plugin_register_vcpu_insn_exec_cb(insn, on_end, QEMU_PLUGIN_CB_NO_REGS, &regions[k]);
    }
  }
}

static void emit(FILE* f, const char* s) {
  if (f)
    fputs(s, f);
  else
    qemu_plugin_outs(s);
}

static void at_exit(qemu_plugin_id_t id, void* u) {
  (void)id;
  (void)u;
  char buf[160];
  FILE* f = out_path ? fopen(out_path, "w") : NULL;
  for (size_t k = 0; k < n_regions; k++) {
    const struct region* r = &regions[k];
    for (size_t i = 0; i < r->n; i++) {
      snprintf(buf, sizeof buf, "%.31s[%zu]=%" PRIu64 "\n", r->name, i, r->counts[i]);
      emit(f, buf);
    }
    if (r->dropped) {
      snprintf(buf, sizeof buf, "%.31s_dropped=%" PRIu64 "\n", r->name, r->dropped);
      emit(f, buf);
    }
  }
  snprintf(buf, sizeof buf, "total_insns=%" PRIu64 "\n", total);
  emit(f, buf);
  if (f) fclose(f);
  if (profile_path) {
    FILE* p = fopen(profile_path, "w");
    for (const struct tb_rec* r = tb_list; p && r; r = r->next) {
      if (r->execs) fprintf(p, "tb 0x%" PRIx64 " %" PRIu64 " %" PRIu64 "\n", r->pc, r->n_insns, r->execs);
    }
    if (p) fclose(p);
  }
}

static int parse_region(const char* spec) {
  struct region* r;
  const char* c1 = strchr(spec, ':');
  char* end;
  if (n_regions == MAX_REGIONS || c1 == NULL || c1 == spec || (size_t)(c1 - spec) >= sizeof r->name)
    return -1;
  r = &regions[n_regions];
  memcpy(r->name, spec, (size_t)(c1 - spec));
  r->name[c1 - spec] = '\0';
  r->begin_pc = strtoull(c1 + 1, &end, 0) & ~1ull;
  if (*end != ':') return -1;
  r->end_pc = strtoull(end + 1, &end, 0) & ~1ull;
  if (*end != '\0' || r->begin_pc == r->end_pc) return -1;
  r->counts = calloc(MAX_PASSES, sizeof *r->counts);
  if (r->counts == NULL) return -1;
  n_regions++;
  return 0;
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc,
                                           char** argv) {
  (void)info;
  for (int i = 0; i < argc; i++) {
    if (strncmp(argv[i], "region=", 7) == 0) {
      if (parse_region(argv[i] + 7) != 0) {
        fprintf(stderr, "insncount: bad region '%s' (want region=NAME:BEGIN:END)\n", argv[i] + 7);
        return -1;
      }
    } else if (strncmp(argv[i], "profile=", 8) == 0) {
      profile_path = argv[i] + 8;
    } else if (strncmp(argv[i], "out=", 4) == 0) {
      out_path = argv[i] + 4;
    } else {
      fprintf(stderr, "insncount: unknown argument '%s'\n", argv[i]);
      return -1;
    }
  }
  if (n_regions == 0) {
    fprintf(stderr, "insncount: no region given\n");
    return -1;
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, tb_trans);
  qemu_plugin_register_atexit_cb(id, at_exit, NULL);
  return 0;
}
