// Selection networks for small medians, built at compile time (private to core/detect).
//
// The network for the median of n values (the one with n / 2 smaller): Batcher's
// odd-even merge sort on the next power of two of wires, the wires past n held at the
// maximum (their comparators are no-ops, or swaps that renaming removes), pruned to the
// comparators the median depends on. Each comparator puts the smaller value in `low` and
// the larger in `high`; registers 0..n-1 hold the inputs, and `median` names the one that
// holds the median at the end. The comparators are constants, so that applying the
// network unrolls into register operations: byte lanes take sixteen medians at a time.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <utility>

#include "simd.hpp"
#if defined(ZENITH_SSE2)
#include <emmintrin.h>
#endif

namespace zenith::detect {

// The median of three, with no branch and no sort.
inline double MedianOfThree(double a, double b, double c) {
  return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

struct Comparator {
  int low = 0, high = 0;
};

template <int Inputs>
struct MedianNetwork {
  static constexpr int kWires = [] {
    int w = 1;
    while (w < Inputs) w <<= 1;
    return w;
  }();
  // Batcher's sort of 2^p wires has (p^2 - p + 4) 2^(p-2) - 1 comparators.
  static constexpr int kMaxComparators = [] {
    int p = 0;
    while ((1 << p) < kWires) ++p;
    return p < 2 ? 1 : (p * p - p + 4) * (1 << (p - 2)) - 1;
  }();
  std::array<Comparator, kMaxComparators> comparators{};
  int size = 0;
  int median = 0;
};

template <int Inputs>
constexpr MedianNetwork<Inputs> MakeMedianNetwork() {
  using Network = MedianNetwork<Inputs>;
  constexpr int kWires = Network::kWires;
  std::array<Comparator, Network::kMaxComparators> forward{};
  int forward_size = 0;
  std::array<int, kWires> reg{};  // the register each wire's value is in
  std::array<bool, kWires> at_max{};
  for (int w = 0; w < kWires; ++w) {
    reg[w] = w;
    at_max[w] = w >= Inputs;
  }
  for (int p = 1; p < kWires; p <<= 1) {
    for (int k = p; k >= 1; k >>= 1) {
      for (int j = k % p; j + k < kWires; j += 2 * k) {
        for (int i = 0; i < k && i < kWires - j - k; ++i) {
          const int a = i + j, b = i + j + k;
          if ((a / (2 * p)) != (b / (2 * p)) || at_max[b]) continue;  // min(x, max) = x
          if (at_max[a]) {  // the values trade places: rename
            const int r = reg[a];
            reg[a] = reg[b];
            reg[b] = r;
            at_max[a] = false;
            at_max[b] = true;
            continue;
          }
          forward[forward_size++] = {reg[a], reg[b]};
        }
      }
    }
  }
  Network network;
  network.median = reg[Inputs / 2];
  std::array<bool, kWires> needed{};
  needed[network.median] = true;
  std::array<Comparator, Network::kMaxComparators> kept{};
  int kept_size = 0;
  for (int i = forward_size - 1; i >= 0; --i) {
    const Comparator c = forward[i];
    if (!needed[c.low] && !needed[c.high]) continue;
    needed[c.low] = needed[c.high] = true;
    kept[kept_size++] = c;
  }
  for (int i = 0; i < kept_size; ++i) network.comparators[i] = kept[kept_size - 1 - i];
  network.size = kept_size;
  return network;
}

template <int Inputs>
inline constexpr MedianNetwork<Inputs> kMedianNetwork = MakeMedianNetwork<Inputs>();

namespace median_network_detail {
template <int Inputs, typename Compare, std::size_t... I>
inline void Apply(Compare& compare, std::index_sequence<I...>) {
  (compare(kMedianNetwork<Inputs>.comparators[I].low, kMedianNetwork<Inputs>.comparators[I].high),
   ...);
}
}  // namespace median_network_detail

// Calls compare(low, high) for each comparator of the median-of-`Inputs` network, in
// order; afterwards register kMedianNetwork<Inputs>.median holds the median.
template <int Inputs, typename Compare>
inline void ApplyMedianNetwork(Compare compare) {
  median_network_detail::Apply<Inputs>(compare,
                                       std::make_index_sequence<kMedianNetwork<Inputs>.size>());
}

#if defined(ZENITH_SSE2)
// The network on unsigned byte lanes: r[i] holds input i of sixteen medians, a lane each;
// afterwards r[kMedianNetwork<Inputs>.median] holds the sixteen medians.
template <int Inputs>
inline void ApplyMedianNetworkToBytes(__m128i* r) {
  ApplyMedianNetwork<Inputs>([r](int low, int high) {
    const __m128i smaller = _mm_min_epu8(r[low], r[high]);
    r[high] = _mm_max_epu8(r[low], r[high]);
    r[low] = smaller;
  });
}
#endif

}  // namespace zenith::detect
