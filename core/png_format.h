// What doe's PNG writer and reader share of the PNG format (PNG specification, sections 5 and 9):
// the signature, big-endian integers and the Paeth predictor.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>

namespace doe::png {

inline constexpr uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

inline uint32_t ReadBe32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

inline void WriteBe32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24), p[1] = static_cast<uint8_t>(v >> 16), p[2] = static_cast<uint8_t>(v >> 8),
  p[3] = static_cast<uint8_t>(v);
}

// Whether `compressed` bytes of deflate data can expand to `raw` bytes: deflate's ratio is at most
// about 1032 : 1 (a 258-byte match in two bits), so a PNG header claiming more is damaged, and is
// refused before an image of the claimed size is allocated.
inline bool DeflateCanExpandTo(size_t compressed, size_t raw) { return raw <= compressed * 1100 + 1024; }

// The Paeth predictor of a byte from its left (a), upper (b) and upper-left (c) neighbours.
inline uint8_t Paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return static_cast<uint8_t>(pa <= pb && pa <= pc ? a : (pb <= pc ? b : c));
}

}  // namespace doe::png
