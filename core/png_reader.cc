#include "core/png_reader.h"

#include <libdeflate.h>

#include <cstring>
#include <fstream>
#include <new>

#include <opencv2/imgcodecs.hpp>

#include "core/png_format.h"

namespace doe {

namespace {

libdeflate_decompressor* Decompressor() {
  struct Holder {
    libdeflate_decompressor* d = libdeflate_alloc_decompressor();
    ~Holder() {
      if (d) libdeflate_free_decompressor(d);
    }
  };
  thread_local Holder holder;
  if (!holder.d) throw std::bad_alloc();
  return holder.d;
}

// Undoes one scanline's filter in place (`prior`: the reconstructed row above, zeros for the first).
bool Unfilter(uint8_t filter, uint8_t* row, const uint8_t* prior, size_t n, size_t bpp) {
  switch (filter) {
    case 0:
      return true;
    case 1:
      for (size_t i = bpp; i < n; ++i) row[i] = static_cast<uint8_t>(row[i] + row[i - bpp]);
      return true;
    case 2:
      for (size_t i = 0; i < n; ++i) row[i] = static_cast<uint8_t>(row[i] + prior[i]);
      return true;
    case 3:
      for (size_t i = 0; i < n; ++i)
        row[i] = static_cast<uint8_t>(row[i] + (((i >= bpp ? row[i - bpp] : 0) + prior[i]) >> 1));
      return true;
    case 4:
      for (size_t i = 0; i < n; ++i)
        row[i] = static_cast<uint8_t>(row[i] + (i >= bpp ? png::Paeth(row[i - bpp], prior[i], prior[i - bpp])
                                                         : png::Paeth(0, prior[i], 0)));
      return true;
    default:
      return false;
  }
}

}  // namespace

std::optional<cv::Mat> DecodeCommonPng(const uint8_t* data, size_t size, int flags) {
  if (size < 8 + 25 || std::memcmp(data, png::kSignature, 8) != 0) return std::nullopt;
  // Chunks: IHDR first, then anything; IDATs consecutive; IEND last. Every CRC is checked.
  uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = -1;
  // The compressed stream: the one IDAT chunk's data in place, or several chunks' copied together.
  // Buffers are kept per thread: a frame's worth of fresh pages costs more than decoding a mask.
  thread_local std::vector<uint8_t> joined;
  joined.clear();
  const uint8_t* idat = nullptr;
  size_t idat_size = 0;
  int idat_chunks = 0;
  bool idat_ended = false;  // a chunk other than IDAT came after them: libpng refuses another IDAT
  bool seen_ihdr = false, seen_iend = false;
  size_t at = 8;
  while (at + 12 <= size && !seen_iend) {
    const uint32_t length = png::ReadBe32(data + at);
    if (length > size - at - 12) return std::nullopt;
    const uint8_t* type = data + at + 4;
    const uint8_t* body = data + at + 8;
    if (libdeflate_crc32(0, type, 4 + length) != png::ReadBe32(body + length)) return std::nullopt;
    const bool critical = (type[0] & 0x20) == 0;
    if (std::memcmp(type, "IHDR", 4) == 0) {
      if (seen_ihdr || length != 13) return std::nullopt;
      width = png::ReadBe32(body), height = png::ReadBe32(body + 4), bit_depth = body[8], colour_type = body[9];
      if (body[10] != 0 || body[11] != 0 || body[12] != 0) return std::nullopt;  // compression, filter, interlace
      seen_ihdr = true;
    } else if (!seen_ihdr) {
      return std::nullopt;
    } else if (std::memcmp(type, "IDAT", 4) == 0) {
      if (idat_ended) return std::nullopt;
      if (idat_chunks++ == 1) joined.assign(idat, idat + idat_size);
      if (idat_chunks == 1) idat = body;
      else joined.insert(joined.end(), body, body + length);
      idat_size += length;
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      seen_iend = true;
    } else if (critical || std::memcmp(type, "tRNS", 4) == 0 || std::memcmp(type, "eXIf", 4) == 0) {
      return std::nullopt;  // PLTE, transparency OpenCV may turn into alpha, an orientation it may apply
    }
    if (idat_chunks > 0 && std::memcmp(type, "IDAT", 4) != 0) idat_ended = true;
    at += 12 + length;
  }
  if (idat_chunks > 1) idat = joined.data();
  if (!seen_iend || idat_size == 0 || width == 0 || height == 0 || width > 65535 || height > 65535) return std::nullopt;
  const bool grey = colour_type == 0, rgb = colour_type == 2;
  if (!((grey && (bit_depth == 8 || bit_depth == 16)) || (rgb && bit_depth == 8))) return std::nullopt;
  // What imdecode makes of it with these flags; anything that needs a conversion beyond grey to BGR
  // is OpenCV's to do.
  const bool want_colour = flags == cv::IMREAD_COLOR;
  if (flags != cv::IMREAD_COLOR && flags != cv::IMREAD_ANYDEPTH && flags != cv::IMREAD_UNCHANGED &&
      flags != cv::IMREAD_GRAYSCALE)
    return std::nullopt;
  if (want_colour && !(rgb || bit_depth == 8)) return std::nullopt;          // 16-bit grey to 8-bit BGR
  if ((flags == cv::IMREAD_ANYDEPTH || flags == cv::IMREAD_GRAYSCALE) && rgb) return std::nullopt;  // to grey
  if (flags == cv::IMREAD_GRAYSCALE && bit_depth == 16) return std::nullopt;  // to 8 bits

  const size_t channels = rgb ? 3 : 1, bpp = channels * static_cast<size_t>(bit_depth / 8);
  const size_t row_bytes = bpp * width, rows = height;
  if (!png::DeflateCanExpandTo(idat_size, rows * (row_bytes + 1))) return std::nullopt;  // damaged: OpenCV's
  thread_local std::vector<uint8_t> raw;
  raw.resize(rows * (row_bytes + 1));
  size_t produced = 0;
  if (libdeflate_zlib_decompress(Decompressor(), idat, idat_size, raw.data(), raw.size(), &produced) !=
          LIBDEFLATE_SUCCESS ||
      produced != raw.size())
    return std::nullopt;
  std::vector<uint8_t> zeros(row_bytes, 0);
  for (size_t y = 0; y < rows; ++y) {
    uint8_t* line = &raw[y * (row_bytes + 1)];
    const uint8_t* prior = y > 0 ? &raw[(y - 1) * (row_bytes + 1) + 1] : zeros.data();
    if (!Unfilter(line[0], line + 1, prior, row_bytes, bpp)) return std::nullopt;
  }
  const int w = static_cast<int>(width), h = static_cast<int>(height);
  cv::Mat out;
  if (rgb || want_colour) {
    out.create(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y) {
      const uint8_t* in = &raw[static_cast<size_t>(y) * (row_bytes + 1) + 1];
      uint8_t* o = out.ptr<uint8_t>(y);
      if (rgb)
        for (int x = 0; x < w; ++x, in += 3, o += 3) o[0] = in[2], o[1] = in[1], o[2] = in[0];
      else
        for (int x = 0; x < w; ++x, o += 3) o[0] = o[1] = o[2] = in[x];
    }
  } else if (bit_depth == 8) {
    out.create(h, w, CV_8UC1);
    for (int y = 0; y < h; ++y) std::memcpy(out.ptr<uint8_t>(y), &raw[static_cast<size_t>(y) * (row_bytes + 1) + 1], row_bytes);
  } else {
    out.create(h, w, CV_16UC1);
    for (int y = 0; y < h; ++y) {
      const uint8_t* in = &raw[static_cast<size_t>(y) * (row_bytes + 1) + 1];
      uint16_t* o = out.ptr<uint16_t>(y);
      for (int x = 0; x < w; ++x) o[x] = static_cast<uint16_t>((in[2 * x] << 8) | in[2 * x + 1]);
    }
  }
  return out;
}

cv::Mat DecodeImage(const std::vector<uint8_t>& bytes, int flags) {
  if (bytes.empty()) return {};
  if (std::optional<cv::Mat> fast = DecodeCommonPng(bytes.data(), bytes.size(), flags)) return *fast;
  return cv::imdecode(bytes, flags);
}

namespace {

// The file's bytes into `bytes` (reused); false when it cannot be read or is empty.
bool ReadFileBytes(const std::filesystem::path& path, std::vector<uint8_t>* bytes) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  const std::streamoff size = in.tellg();
  if (size <= 0) return false;
  bytes->resize(static_cast<size_t>(size));
  in.seekg(0);
  return static_cast<bool>(in.read(reinterpret_cast<char*>(bytes->data()), size));
}

}  // namespace

cv::Mat ReadImageFile(const std::filesystem::path& path, int flags) {
  thread_local std::vector<uint8_t> bytes;
  if (!ReadFileBytes(path, &bytes)) return {};
  return DecodeImage(bytes, flags);
}

}  // namespace doe
