// Exact summation (frag/exact_sum.h).
#include "frag/exact_sum.h"

#include <cmath>

namespace frag {

void ExactSum::add_special(double x) {
  special_sum_ = special_ ? special_sum_ + x : x;
  special_ = true;
}

void ExactSum::fold_fast() {
  static_assert(kFastLo % kDigitBits == 0, "the fast window starts on a digit");
  const bool neg = fast_ < 0;
  auto u = static_cast<unsigned __int128>(neg ? -fast_ : fast_);  // |fast_| < 2^126: no overflow
  for (int j = kFastLo / kDigitBits; u != 0; ++j, u >>= kDigitBits) {
    const auto d = static_cast<std::int64_t>(static_cast<std::uint64_t>(u) & 0xffffffffu);
    limb_[j] += neg ? -d : d;
  }
  fast_ = 0;
  fast_pending_ = 0;
  if (++pending_ == kMaxPending) normalize();
}

void ExactSum::normalize() {
  for (int i = 0; i + 1 < kLimbs; ++i) {
    const std::int64_t c = limb_[i] >> kDigitBits;  // floor division by 2^32
    limb_[i] -= c * (std::int64_t{1} << kDigitBits);
    limb_[i + 1] += c;
  }
  pending_ = 0;
}

void ExactSum::merge(const ExactSum& o) {
  // Both sides normalised first: each limb then holds a digit below 2^32, so
  // the sum of two stays far from overflow.
  ExactSum b = o;
  b.fold_fast();
  b.normalize();
  fold_fast();
  normalize();
  for (int i = 0; i < kLimbs; ++i) limb_[i] += b.limb_[i];
  pending_ = 1;
  if (o.special_) add_special(o.special_sum_);
}

double ExactSum::value() const {
  if (special_) return special_sum_;  // inf, -inf or NaN whatever the finite part
  ExactSum a = *this;
  a.fold_fast();
  a.normalize();
  const bool negative = a.limb_[kLimbs - 1] < 0;
  if (negative) {
    for (auto& l : a.limb_) l = -l;
    a.normalize();
  }
  int k = kLimbs - 1;
  while (k >= 0 && a.limb_[k] == 0) --k;
  if (k < 0) return 0.0;
  // The top three digits (up to 96 bits) and whether anything lies below them.
  unsigned __int128 mant = 0;
  for (int j = k; j >= k - 2; --j)
    mant = (mant << kDigitBits) | static_cast<std::uint64_t>(j >= 0 ? a.limb_[j] : 0);
  const int lsb = (k - 2) * kDigitBits;  // bit position of mant's bit 0 (may be negative: those digits are 0)
  bool sticky = false;
  for (int j = 0; j < k - 2; ++j) sticky |= a.limb_[j] != 0;
  const auto hi = static_cast<std::uint64_t>(mant >> 64), lo = static_cast<std::uint64_t>(mant);
  const int length = hi ? 128 - std::countl_zero(hi) : 64 - std::countl_zero(lo);
  const int shift = length - 53;
  // shift >= 12: the top digit is not zero and sits at bits 64-95 of mant
  std::uint64_t kept;
  kept = static_cast<std::uint64_t>(mant >> shift);
  const unsigned __int128 rem = mant & ((static_cast<unsigned __int128>(1) << shift) - 1);
  const unsigned __int128 half = static_cast<unsigned __int128>(1) << (shift - 1);
  if (rem > half || (rem == half && (sticky || (kept & 1)))) ++kept;  // to nearest, ties to even
  // kept <= 2^53 is exact in a double; the scaling is exact unless it overflows (to inf)
  const double r = std::ldexp(static_cast<double>(kept), lsb + shift - 1074);
  return negative ? -r : r;
}

double exact_sum(std::span<const double> values) {
  ExactSum s;
  for (double v : values) s.add(v);
  return s.value();
}

}  // namespace frag
