#pragma once
// Exact, order-independent summation of doubles (issue #18): a fixed-point
// superaccumulator that holds every finite double exactly (from the smallest
// subnormal, 2^-1074, to the largest, below 2^1024, with room for 2^31 terms
// between normalisations), in 32-bit digits kept in 64-bit signed limbs
// (R. M. Neal, "Fast exact summation using small and large
// superaccumulators", 2015: the small one). Integer addition is associative,
// so the sum of a set of terms is the same in any order, in any grouping
// (per thread, per block, per rank: merge() the partial accumulators), and
// value() rounds it once, to the nearest double (ties to even).
//
// Non-finite terms are summed apart in floating point (inf + -inf = NaN, NaN
// wins) and make value() non-finite, as a floating-point sum would.
//
//   frag::ExactSum s;
//   for (double x : terms) s.add(x);
//   double total = s.value();
//
// Cost: a few integer operations per term (no branch on the data besides the
// exponent's), and 552 bytes of state.
#include <array>
#include <bit>
#include <cstdint>
#include <span>

namespace frag {

class ExactSum {
 public:
  static constexpr int kDigitBits = 32;
  static constexpr int kLimbs = 67;  // 2098 bits of finite doubles, 32-bit digits, one limb of carry and sign

  void add(double x) {
    const auto bits = std::bit_cast<std::uint64_t>(x);
    const int biased = static_cast<int>((bits >> 52) & 0x7ff);
    if (biased == 0x7ff) {  // inf, NaN
      add_special(x);
      return;
    }
    std::uint64_t m = bits & ((std::uint64_t{1} << 52) - 1);
    if (m == 0 && biased == 0) return;  // +-0
    if (biased != 0) m |= std::uint64_t{1} << 52;
    // x = m 2^(pos - 1074), pos >= 0
    const int pos = biased == 0 ? 0 : biased - 1;
    // Fast path: terms of magnitude about 2^-30 to 2^31 go into one 128-bit
    // integer in units of 2^(kFastLo - 1074), folded into the limbs every
    // kFastMax terms (exact as well; the limbs' path would do the same sum).
    const auto off = static_cast<unsigned>(pos - kFastLo);
    if (off < kFastWidth) {
      const __int128 w = static_cast<__int128>(m) << off;  // < 2^114
      fast_ += (bits >> 63) ? -w : w;
      if (++fast_pending_ == kFastMax) fold_fast();
      return;
    }
    const int i = pos >> 5, s = pos & 31;
    const unsigned __int128 w = static_cast<unsigned __int128>(m) << s;  // < 2^84
    const auto d0 = static_cast<std::int64_t>(static_cast<std::uint64_t>(w) & 0xffffffffu);
    const auto d1 = static_cast<std::int64_t>(static_cast<std::uint64_t>(w >> 32) & 0xffffffffu);
    const auto d2 = static_cast<std::int64_t>(static_cast<std::uint64_t>(w >> 64));
    if (bits >> 63) {
      limb_[i] -= d0;
      limb_[i + 1] -= d1;
      limb_[i + 2] -= d2;
    } else {
      limb_[i] += d0;
      limb_[i + 1] += d1;
      limb_[i + 2] += d2;
    }
    if (++pending_ == kMaxPending) normalize();
  }
  ExactSum& operator+=(double x) {
    add(x);
    return *this;
  }
  // Adds another accumulator (a partial sum over other terms): exact.
  void merge(const ExactSum& o);
  ExactSum& operator+=(const ExactSum& o) {
    merge(o);
    return *this;
  }
  // The sum, rounded once to the nearest double (ties to even); +0 for an empty or zero sum.
  double value() const;
  void clear() { *this = ExactSum(); }

 private:
  static constexpr std::uint32_t kMaxPending = std::uint32_t{1} << 30;  // limbs stay below 2^63
  static constexpr int kFastLo = 992;          // pos of the fast window's unit, a multiple of 32 (limb 31)
  static constexpr unsigned kFastWidth = 61;   // m 2^off < 2^114 for off < 61
  static constexpr std::uint32_t kFastMax = std::uint32_t{1} << 12;  // |fast_| < 2^126
  void add_special(double x);
  void normalize();  // carries: digits in [0, 2^32), the top limb signed
  void fold_fast();  // fast_ into the limbs, then 0

  std::array<std::int64_t, kLimbs> limb_{};
  __int128 fast_ = 0;               // the fast window's terms, in units of 2^(kFastLo - 1074)
  std::uint32_t fast_pending_ = 0;  // terms in fast_
  std::uint32_t pending_ = 0;  // terms (or merges) since the last normalisation
  bool special_ = false;       // a non-finite term was added
  double special_sum_ = 0;     // the non-finite terms, summed in floating point
};

// The exact sum of the values, correctly rounded: the same for any order.
double exact_sum(std::span<const double> values);

}  // namespace frag
