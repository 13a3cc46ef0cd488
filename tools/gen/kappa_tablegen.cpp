// hlad-kappagen: builds the firmware's aggressiveness table (docs/model.md, "Aggressiveness") from the exact
// Mamdani inference (tools/gen/fuzzy_mamdani.hpp) and checks it before writing it.
//   hlad-kappagen OUT.hpp --nv NV --nr NR [--tol 0.005]
//       kappa on a uniform (NV+1) x (NR+1) node grid over [0, 20] m/s x [0, 0.24] rad/s, Q14
//       values (const data, flash) in the block form below where the grid allows it, else as
//       int16 (the triangle when symmetric). Fails (exit 1, nothing written) if the worst bilinear
//       error against the exact inference on the dense 400 x 240 grid exceeds --tol.
//   hlad-kappagen --search [--tol 0.005]
//       the measurement that chose NV and NR: for node counts that are multiples of 4 (so nodes
//       fall on the membership functions' breakpoints 5 m/s and 0.06 rad/s), the worst error, and
//       the smallest table that meets --tol.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "tools/gen/fuzzy_mamdani.hpp"

namespace {

using hlad::fuzzy::kRMax;
using hlad::fuzzy::kVMax;

constexpr int kFracBits = 14;  // Q14s storage (firmware/fixed/units.hpp)
constexpr int kDenseV = 400;   // the dense check grid of the table test
constexpr int kDenseR = 240;
constexpr double kDefaultTol = 0.005;  // table accuracy target (docs/model.md, "Aggressiveness")

struct Table {
  int nv = 0, nr = 0;
  std::vector<int> q;  // (nv+1)*(nr+1) Q14 raws, row-major by v
  int at(int i, int j) const { return q[static_cast<size_t>(i * (nr + 1) + j)]; }
};

Table build(int nv, int nr) {
  Table t;
  t.nv = nv;
  t.nr = nr;
  t.q.resize(static_cast<size_t>((nv + 1) * (nr + 1)));
  for (int i = 0; i <= nv; ++i) {
    for (int j = 0; j <= nr; ++j) {
      const double k = hlad::fuzzy::kappa_inference(kVMax * i / nv, kRMax * j / nr);
      t.q[static_cast<size_t>(i * (nr + 1) + j)] = static_cast<int>(std::lround(k * (1 << kFracBits)));
    }
  }
  return t;
}

// The firmware's lookup in double (the stored Q14 values, the same override).
double lookup(const Table& t, double v, double r) {
  r = std::fabs(r);
  if (v >= kVMax || r >= kRMax) return 1.0;
  v = std::max(v, 0.0);
  const double pv = v / kVMax * t.nv, pr = r / kRMax * t.nr;
  const int i = std::min(static_cast<int>(pv), t.nv - 1), j = std::min(static_cast<int>(pr), t.nr - 1);
  const double fv = pv - i, fr = pr - j;
  const double s = 1.0 / (1 << kFracBits);
  const double a0 = t.at(i, j) + (t.at(i + 1, j) - t.at(i, j)) * fv;
  const double a1 = t.at(i, j + 1) + (t.at(i + 1, j + 1) - t.at(i, j + 1)) * fv;
  return (a0 + (a1 - a0) * fr) * s;
}

struct Dense {
  std::vector<double> v, r, k;  // k[iv*kDenseR + ir]
};

// The dense grid includes both ends of each axis, so the override at the maxima is checked too.
Dense dense_exact() {
  Dense d;
  for (int i = 0; i < kDenseV; ++i) d.v.push_back(kVMax * i / (kDenseV - 1));
  for (int j = 0; j < kDenseR; ++j) d.r.push_back(kRMax * j / (kDenseR - 1));
  d.k.resize(static_cast<size_t>(kDenseV * kDenseR));
  for (int i = 0; i < kDenseV; ++i) {
    for (int j = 0; j < kDenseR; ++j) {
      d.k[static_cast<size_t>(i * kDenseR + j)] =
          hlad::fuzzy::kappa_exact(d.v[static_cast<size_t>(i)], d.r[static_cast<size_t>(j)]);
    }
  }
  return d;
}

double worst_error(const Table& t, const Dense& d, double* at_v = nullptr, double* at_r = nullptr) {
  double worst = 0.0;
  for (int i = 0; i < kDenseV; ++i) {
    for (int j = 0; j < kDenseR; ++j) {
      const double v = d.v[static_cast<size_t>(i)], r = d.r[static_cast<size_t>(j)];
      const double e = std::fabs(lookup(t, v, r) - d.k[static_cast<size_t>(i * kDenseR + j)]);
      if (e > worst) {
        worst = e;
        if (at_v) *at_v = v;
        if (at_r) *at_r = r;
      }
    }
  }
  return worst;
}

int search(double tol) {
  const Dense d = dense_exact();
  // How far the 4000-point centroid is from a 100000-point one (the "exact" value's own error).
  double res_err = 0.0;
  for (int i = 0; i <= 40; ++i) {
    for (int j = 0; j <= 24; ++j) {
      const double v = kVMax * i / 40.0, r = kRMax * j / 24.0;
      res_err = std::max(res_err, std::fabs(hlad::fuzzy::kappa_inference(v, r, hlad::fuzzy::kMinResolution) -
                                            hlad::fuzzy::kappa_inference(v, r, 100000)));
    }
  }
  std::printf("centroid on %d vs 100000 points: max difference %.3g (41 x 25 nodes)\n",
              hlad::fuzzy::kMinResolution, res_err);
  int best_nodes = 0, best_nv = 0, best_nr = 0;
  double best_err = 0.0;
  std::printf("  nv   nr  nodes  worst_error\n");
  for (int nv = 4; nv <= 128; nv += 4) {
    for (int nr = 4; nr <= 128; nr += 4) {
      const int nodes = (nv + 1) * (nr + 1);
      if (best_nodes != 0 && nodes >= best_nodes) break;  // cannot beat the best any more
      const double e = worst_error(build(nv, nr), d);
      if (e <= tol) {
        std::printf("%4d %4d %6d  %.5f\n", nv, nr, nodes, e);
        best_nodes = nodes;
        best_nv = nv;
        best_nr = nr;
        best_err = e;
        break;  // the smallest nr for this nv
      }
    }
  }
  if (best_nodes == 0) {
    std::printf("no table up to 129 x 129 meets %.4g\n", tol);
    return 1;
  }
  std::printf("smallest: nv=%d nr=%d (%d x %d nodes, %d bytes as int16), worst error %.5f\n", best_nv,
              best_nr, best_nv + 1, best_nr + 1, best_nodes * 2, best_err);
  return 0;
}

// cell() for the plain forms: the four corners read one by one.
constexpr const char* kPlainCell =
    "\n// Cell (i, j)'s corners (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1) (zeros outside).\n"
    "constexpr void cell(int i, int j, int16_t (&q)[4]) {\n"
    "  const bool in = i >= 0 && j >= 0 && i < kVIntervals && j < kRIntervals;\n"
    "  q[0] = in ? node(i, j) : int16_t{0};\n  q[1] = in ? node(i + 1, j) : int16_t{0};\n"
    "  q[2] = in ? node(i, j + 1) : int16_t{0};\n  q[3] = in ? node(i + 1, j + 1) : int16_t{0};\n"
    "}\n";

// The block form. The membership functions' peaks fall on every kBlockParts-th part of each
// axis, so the grid splits into kBlockParts x kBlockParts blocks of (n/kBlockParts + 1)^2 nodes
// (neighbours share their edge nodes), each between four rule peaks. Several blocks are the same
// up to a swap of the axes and flips (the rule base's symmetries): one block of each class is
// stored, as its triangle when it is itself symmetric, each node a few-bit index into that
// class's own sorted values. A block's form maps its (a, b) to its class's stored block: swap,
// then a -> kBlock - a, then b -> kBlock - b; the triangle keeps a <= b.
constexpr int kBlockParts = 4;
constexpr unsigned kSwap = 1U, kFlipA = 2U, kFlipB = 4U, kTriangle = 8U;

struct BlockCode {
  int block = 0;  // intervals per block
  struct Form {
    int bit_offset, value_offset, bits;
    unsigned form;
  };
  std::vector<Form> forms;  // kBlockParts^2, row-major by v's block
  std::vector<int> values;  // every class's sorted values, one after the other
  std::vector<uint8_t> bytes;
  int classes = 0;

  int read(int i, int j) const {  // exactly what the generated node() does
    const int bi = std::min(i / block, kBlockParts - 1), bj = std::min(j / block, kBlockParts - 1);
    const Form& f = forms[static_cast<size_t>(bi * kBlockParts + bj)];
    int a = i - bi * block, b = j - bj * block;
    if (f.form & kSwap) std::swap(a, b);
    if (f.form & kFlipA) a = block - a;
    if (f.form & kFlipB) b = block - b;
    if ((f.form & kTriangle) && a > b) std::swap(a, b);
    const int idx = (f.form & kTriangle) ? a * (2 * (block + 1) - a + 1) / 2 + (b - a) : a * (block + 1) + b;
    const int at = f.bit_offset + idx * f.bits;
    const unsigned w =
        bytes[static_cast<size_t>(at >> 3)] | (unsigned{bytes[static_cast<size_t>((at >> 3) + 1)]} << 8);
    return values[static_cast<size_t>(f.value_offset +
                                      static_cast<int>((w >> (at & 7)) & ((1U << f.bits) - 1U)))];
  }
};

// The block form of t, or false when t has not the shape for it (square grid, parts that divide
// it, at most 9 bits an index so that two bytes hold one) or a node would not read back.
bool block_code(const Table& t, BlockCode* out) {
  if (t.nv != t.nr || t.nv % kBlockParts != 0) return false;
  BlockCode c;
  c.block = t.nv / kBlockParts;
  const int n = c.block;
  const auto at = [&](int bi, int bj, int a, int b) { return t.at(bi * n + a, bj * n + b); };
  struct Class {
    int bi, bj;  // the stored block
    bool triangle;
  };
  std::vector<Class> classes;
  std::vector<int> class_of;
  for (int bi = 0; bi < kBlockParts; ++bi) {
    for (int bj = 0; bj < kBlockParts; ++bj) {
      BlockCode::Form f{0, 0, 0, 0U};
      int found = -1;
      for (size_t k = 0; k < classes.size() && found < 0; ++k) {
        for (unsigned form = 0; form < 8U && found < 0; ++form) {
          bool same = true;
          for (int a = 0; a <= n && same; ++a) {
            for (int b = 0; b <= n && same; ++b) {
              int ca = a, cb = b;
              if (form & kSwap) std::swap(ca, cb);
              if (form & kFlipA) ca = n - ca;
              if (form & kFlipB) cb = n - cb;
              same = at(bi, bj, a, b) == at(classes[k].bi, classes[k].bj, ca, cb);
            }
          }
          if (same) {
            found = static_cast<int>(k);
            f.form = form | (classes[k].triangle ? kTriangle : 0U);
          }
        }
      }
      if (found < 0) {
        bool sym = true;
        for (int a = 0; a <= n && sym; ++a) {
          for (int b = 0; b < a && sym; ++b) sym = at(bi, bj, a, b) == at(bi, bj, b, a);
        }
        classes.push_back(Class{bi, bj, sym});
        found = static_cast<int>(classes.size()) - 1;
        f.form = sym ? kTriangle : 0U;
      }
      class_of.push_back(found);
      c.forms.push_back(f);
    }
  }
  // Each class's values and indices.
  std::vector<BlockCode::Form> class_form;
  std::vector<std::pair<int, int>> bits_at;  // (bit position, index) to write
  int bit = 0;
  for (const Class& k : classes) {
    std::vector<int> stored;
    for (int a = 0; a <= n; ++a) {
      for (int b = k.triangle ? a : 0; b <= n; ++b) stored.push_back(at(k.bi, k.bj, a, b));
    }
    std::vector<int> v(stored);
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    int bits = 1;
    while ((1 << bits) < static_cast<int>(v.size())) ++bits;
    if (bits > 9) return false;
    class_form.push_back(BlockCode::Form{bit, static_cast<int>(c.values.size()), bits, 0U});
    for (int s : stored) {
      const int idx = static_cast<int>(std::lower_bound(v.begin(), v.end(), s) - v.begin());
      bits_at.emplace_back(bit, idx);
      bit += bits;
    }
    c.values.insert(c.values.end(), v.begin(), v.end());
  }
  if (bit >= (1 << 16) || c.values.size() >= (1U << 16)) return false;  // the uint16 offsets
  c.bytes.assign(static_cast<size_t>((bit + 7) / 8 + 1), 0);            // + the read window's pad byte
  for (size_t k = 0; k < bits_at.size(); ++k) {
    const int width =
        k + 1 < bits_at.size() ? bits_at[k + 1].first - bits_at[k].first : bit - bits_at[k].first;
    for (int b = 0; b < width; ++b) {
      if ((bits_at[k].second >> b) & 1) {
        const int p = bits_at[k].first + b;
        c.bytes[static_cast<size_t>(p >> 3)] |= static_cast<uint8_t>(1U << (p & 7));
      }
    }
  }
  for (size_t b = 0; b < c.forms.size(); ++b) {
    const BlockCode::Form& k = class_form[static_cast<size_t>(class_of[b])];
    c.forms[b].bit_offset = k.bit_offset;
    c.forms[b].value_offset = k.value_offset;
    c.forms[b].bits = k.bits;
  }
  c.classes = static_cast<int>(classes.size());
  // Every node of the grid read back the way node() reads it.
  for (int i = 0; i <= t.nv; ++i) {
    for (int j = 0; j <= t.nr; ++j) {
      if (c.read(i, j) != t.at(i, j)) {
        std::fprintf(stderr, "hlad-kappagen: block form reads node (%d, %d) as %d, not %d\n", i, j,
                     c.read(i, j), t.at(i, j));
        return false;
      }
    }
  }
  *out = c;
  return true;
}

int write(const char* path, int nv, int nr, double tol) {
  const Table t = build(nv, nr);
  const Dense d = dense_exact();
  double wv = 0.0, wr = 0.0;
  const double err = worst_error(t, d, &wv, &wr);
  if (err > tol) {
    std::fprintf(stderr, "hlad-kappagen: %d x %d table has worst error %.5f at v=%.4f r=%.5f > %.4g\n",
                 nv + 1, nr + 1, err, wv, wr, tol);
    return 1;
  }
  // kappa(v, r) on the normalised universes is symmetric for the Table I membership functions
  // (v / 20 and |r| / 0.24 share their shapes and the rule base is symmetric): with as many nodes
  // on both axes, node (i, j) = node (j, i) exactly, and only the triangle j >= i is stored.
  bool symmetric = nv == nr;
  for (int i = 0; symmetric && i <= nv; ++i) {
    for (int j = 0; symmetric && j < i; ++j) {
      symmetric = t.at(i, j) == t.at(j, i);
    }
  }
  const int nodes = symmetric ? (nv + 1) * (nv + 2) / 2 : (nv + 1) * (nr + 1);
  BlockCode code;
  const bool packed = block_code(t, &code);
  const int flash_bytes = packed ? static_cast<int>(code.values.size()) * 2 +
                                       static_cast<int>(code.bytes.size()) + kBlockParts * kBlockParts * 6
                                 : nodes * 2;
  std::ofstream out(path);
  if (!out) {
    std::fprintf(stderr, "%s: cannot write\n", path);
    return 1;
  }
  char line[256];
  out << "// Generated by hlad-kappagen from tools/gen/fuzzy_mamdani.hpp (docs/model.md, "
         "\"Aggressiveness\"). Do not edit.\n"
         "// kappa(v, |r|) of the exact Mamdani inference (no override) on a uniform node grid;\n"
         "// node (i, j) is v = i * kVStep, |r| = j * kRStep, value node(i, j) / 2^14.\n"
         "#pragma once\n\n#include <cstdint>\n\nnamespace hlad::aggressiveness::table {\n\n";
  std::snprintf(line, sizeof line,
                "inline constexpr int kVIntervals = %d;\ninline constexpr int kRIntervals = %d;\n", nv, nr);
  out << line;
  out << "inline constexpr double kVMax = 20.0;  // m/s, universe maximum\n"
         "inline constexpr double kRMax = 0.24;  // rad/s, universe maximum\n"
         "inline constexpr double kVStep = kVMax / kVIntervals;  // m/s\n"
         "inline constexpr double kRStep = kRMax / kRIntervals;  // rad/s\n"
         "inline constexpr int kFracBits = 14;  // Q14s\n";
  std::snprintf(line, sizeof line,
                "// Worst |bilinear - exact| on the dense %d x %d grid, measured by the generator.\n"
                "inline constexpr double kMeasuredWorstError = %.6f;\n"
                "inline constexpr unsigned kFlashBytes = %d;\n",
                kDenseV, kDenseR, err, flash_bytes);
  out << line;
  if (packed) {
    out << "// Block form: the grid's kBlockParts x kBlockParts blocks of kBlock + 1 nodes a side (edges\n"
           "// shared) between the rule peaks; the blocks alike up to a swap of the axes and flips share\n"
           "// one stored block. A block's form maps its node (a, b) to the stored one (swap, then\n"
           "// a -> kBlock - a, then b -> kBlock - b; kTriangle: a <= b, the stored block is symmetric),\n"
           "// whose index (bits wide, at bit_offset, least significant bit first) selects one of the\n"
           "// class's sorted values from value_offset. The generator read every node back before writing.\n"
           "inline constexpr bool kSymmetric = true;\n";
    std::snprintf(line, sizeof line,
                  "inline constexpr int kBlockParts = %d;\ninline constexpr int kBlock = %d;  // intervals\n"
                  "inline constexpr int kBlockClasses = %d;\n"
                  "inline constexpr unsigned kSwap = %uU, kFlipA = %uU, kFlipB = %uU, kTriangle = %uU;\n\n",
                  kBlockParts, code.block, code.classes, kSwap, kFlipA, kFlipB, kTriangle);
    out << line;
    out << "struct BlockForm {\n  uint16_t bit_offset;\n  uint16_t value_offset;\n  uint8_t bits;\n  uint8_t "
           "form;\n};\n\n";
    std::snprintf(line, sizeof line, "inline constexpr BlockForm kBlockForms[%d] = {\n",
                  kBlockParts * kBlockParts);
    out << line;
    for (const auto& f : code.forms) {
      std::snprintf(line, sizeof line, "    {%d, %d, %d, %u},\n", f.bit_offset, f.value_offset, f.bits,
                    f.form);
      out << line;
    }
    out << "};\n\n";
    std::snprintf(line, sizeof line, "inline constexpr int16_t kKappaQ14Values[%d] = {",
                  static_cast<int>(code.values.size()));
    out << line;
    for (size_t k = 0; k < code.values.size(); ++k) {
      std::snprintf(line, sizeof line, "%s%d,", k % 16 == 0 ? "\n    " : " ", code.values[k]);
      out << line;
    }
    std::snprintf(line, sizeof line, "\n};\n\ninline constexpr uint8_t kKappaIndex[%d] = {",
                  static_cast<int>(code.bytes.size()));
    out << line;
    for (size_t k = 0; k < code.bytes.size(); ++k) {
      std::snprintf(line, sizeof line, "%s%d,", k % 24 == 0 ? "\n    " : " ", code.bytes[k]);
      out << line;
    }
    out << "\n};\n\n"
           "// Node (a, b) of block form f's block (0 <= a, b <= kBlock), read from its class's block.\n"
           "constexpr int16_t read(const BlockForm& f, int a, int b) {\n"
           "  if (f.form & kSwap) {\n    const int x = a;\n    a = b;\n    b = x;\n  }\n"
           "  if (f.form & kFlipA) a = kBlock - a;\n"
           "  if (f.form & kFlipB) b = kBlock - b;\n"
           "  if ((f.form & kTriangle) && a > b) {\n    const int x = a;\n    a = b;\n    b = x;\n  }\n"
           "  const int idx = (f.form & kTriangle) ? a * (2 * (kBlock + 1) - a + 1) / 2 + (b - a) : a * "
           "(kBlock + 1) + b;\n"
           "  const unsigned at = f.bit_offset + static_cast<unsigned>(idx) * f.bits;\n"
           "  const unsigned window = kKappaIndex[at >> 3] | (static_cast<unsigned>(kKappaIndex[(at >> 3) + "
           "1]) << 8);\n"
           "  return kKappaQ14Values[f.value_offset + ((window >> (at & 7U)) & ((1U << f.bits) - 1U))];\n"
           "}\n\n"
           "constexpr int block_of(int i) {\n"
           "  return i / kBlock < kBlockParts ? i / kBlock : kBlockParts - 1;\n"
           "}\n\n"
           "// Node (i, j) for 0 <= i <= kVIntervals, 0 <= j <= kRIntervals; 0 outside the grid.\n"
           "constexpr int16_t node(int i, int j) {\n"
           "  if (i < 0 || j < 0 || i > kVIntervals || j > kRIntervals) return 0;\n"
           "  const int bi = block_of(i);\n"
           "  const int bj = block_of(j);\n"
           "  return read(kBlockForms[bi * kBlockParts + bj], i - bi * kBlock, j - bj * kBlock);\n"
           "}\n\n"
           "// Cell (i, j)'s corners (i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1) for 0 <= i < "
           "kVIntervals,\n"
           "// 0 <= j < kRIntervals (zeros outside): a cell lies in one block, whose form is found once.\n"
           "constexpr void cell(int i, int j, int16_t (&q)[4]) {\n"
           "  if (i < 0 || j < 0 || i >= kVIntervals || j >= kRIntervals) {\n"
           "    q[0] = q[1] = q[2] = q[3] = 0;\n    return;\n  }\n"
           "  const int bi = block_of(i);\n"
           "  const int bj = block_of(j);\n"
           "  const BlockForm& f = kBlockForms[bi * kBlockParts + bj];\n"
           "  const int a = i - bi * kBlock;\n"
           "  const int b = j - bj * kBlock;\n"
           "  q[0] = read(f, a, b);\n  q[1] = read(f, a + 1, b);\n  q[2] = read(f, a, b + 1);\n"
           "  q[3] = read(f, a + 1, b + 1);\n"
           "}\n";
  } else if (symmetric) {
    out << "// Symmetric: node(i, j) = node(j, i) was checked on every node; row i of the triangle\n"
           "// holds j = i .. kRIntervals and starts at i * (2 * (kRIntervals + 1) - i + 1) / 2.\n"
           "inline constexpr bool kSymmetric = true;\n\n";
    std::snprintf(line, sizeof line, "inline constexpr int16_t kKappaQ14Tri[%d] = {\n", nodes);
    out << line;
    for (int i = 0; i <= nv; ++i) {
      out << "    ";
      for (int j = i; j <= nr; ++j) {
        std::snprintf(line, sizeof line, "%d,%s", t.at(i, j), j < nr ? " " : "");
        out << line;
      }
      std::snprintf(line, sizeof line, "  // v = %.4f\n", kVMax * i / nv);
      out << line;
    }
    out << "};\n\n"
           "constexpr int16_t node(int i, int j) {\n"
           "  const int a = i < j ? i : j;\n"
           "  const int b = i < j ? j : i;\n"
           "  const unsigned k = static_cast<unsigned>(a * (2 * (kRIntervals + 1) - a + 1) / 2 + (b - a));\n"
           "  // k is in range for 0 <= i, j <= kRIntervals; the test keeps the read defined for any i, j.\n"
           "  return k < sizeof kKappaQ14Tri / sizeof kKappaQ14Tri[0] ? kKappaQ14Tri[k] : int16_t{0};\n"
           "}\n"
        << kPlainCell;
  } else {
    out << "inline constexpr bool kSymmetric = false;\n\n";
    out << "inline constexpr int16_t kKappaQ14[kVIntervals + 1][kRIntervals + 1] = {\n";
    for (int i = 0; i <= nv; ++i) {
      out << "    {";
      for (int j = 0; j <= nr; ++j) {
        std::snprintf(line, sizeof line, "%s%d", j ? ", " : "", t.at(i, j));
        out << line;
      }
      std::snprintf(line, sizeof line, "},  // v = %.4f\n", kVMax * i / nv);
      out << line;
    }
    out << "};\n\n"
           "constexpr int16_t node(int i, int j) {\n"
           "  return kKappaQ14[static_cast<unsigned>(i)][static_cast<unsigned>(j)];\n"
           "}\n"
        << kPlainCell;
  }
  out << "\n}  // namespace hlad::aggressiveness::table\n";
  std::printf("hlad-kappagen: %d x %d nodes, %s, %d bytes, worst error %.5f (tol %.4g)\n", nv + 1, nr + 1,
              packed ? "blocks alike up to symmetries stored once, indices into their values"
                     : (symmetric ? "symmetric (triangle stored)" : "full"),
              flash_bytes, err, tol);
  return out ? 0 : 1;
}

int usage() {
  std::fprintf(stderr,
               "usage: hlad-kappagen OUT.hpp --nv NV --nr NR [--tol T]\n"
               "       hlad-kappagen --search [--tol T]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const char* out = nullptr;
  bool do_search = false;
  int nv = 0, nr = 0;
  double tol = kDefaultTol;
  for (int a = 1; a < argc; ++a) {
    const bool has_value = a + 1 < argc;
    if (std::strcmp(argv[a], "--search") == 0) {
      do_search = true;
    } else if (std::strcmp(argv[a], "--nv") == 0 && has_value) {
      nv = std::atoi(argv[++a]);
    } else if (std::strcmp(argv[a], "--nr") == 0 && has_value) {
      nr = std::atoi(argv[++a]);
    } else if (std::strcmp(argv[a], "--tol") == 0 && has_value) {
      tol = std::atof(argv[++a]);
    } else if (argv[a][0] != '-' && !out) {
      out = argv[a];
    } else {
      return usage();
    }
  }
  if (do_search) return search(tol);
  if (!out || nv < 1 || nr < 1 || nv > 256 || nr > 256) return usage();
  return write(out, nv, nr, tol);
}
