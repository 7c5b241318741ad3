#include "core/png_writer.h"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <isa-l/igzip_lib.h>
#include <libdeflate.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/png_format.h"
#include "core/text.h"

namespace doe {

void PngEncoding::Check() const {
  if (deflater == PngDeflater::kLibdeflate && (level < 0 || level > 12))
    throw InputError("PNG compression level must be 0-12 with libdeflate, got " + std::to_string(level));
  if (deflater == PngDeflater::kIsal && (level < 0 || level > ISAL_DEF_MAX_LEVEL))
    throw InputError("PNG compression level must be 0-" + std::to_string(ISAL_DEF_MAX_LEVEL) + " with ISA-L, got " +
                     std::to_string(level));
  if (deflater != PngDeflater::kLibdeflate && deflater != PngDeflater::kIsal)
    throw InputError("unknown PNG deflater " + std::to_string(static_cast<int>(deflater)));
  if (static_cast<uint8_t>(filter) > 4) throw InputError("unknown PNG filter " + std::to_string(static_cast<int>(filter)));
}

// Chosen with png_benchmark.cc on rendered 640x480 frames (README, "Throughput"): per kind, the
// fastest filter, deflater and level whose file is at most 3 % larger than OpenCV's imwrite at zlib
// level 1 (what doe render wrote before), and of two within 0.05 ms the smaller file. Every kind: Up
// (rendered surfaces and labels are coherent from row to row) on ISA-L, about twice as fast as
// libdeflate's fastest level at 1-4 % more bytes; colour at ISA-L's level 2 (as fast as its 1 here,
// and smaller).
PngEncoding ColorPngEncoding() { return {PngFilter::kUp, 2, PngDeflater::kIsal}; }
PngEncoding DepthPngEncoding() { return {PngFilter::kUp, 1, PngDeflater::kIsal}; }
PngEncoding LabelPngEncoding() { return {PngFilter::kUp, 1, PngDeflater::kIsal}; }
PngEncoding MaskPngEncoding() { return {PngFilter::kUp, 1, PngDeflater::kIsal}; }

PngEncoding WithCompression(PngEncoding base, int zlib_level) {
  if (zlib_level < 0 || zlib_level > 9)
    throw InputError("PNG compression must be 0-9 (zlib's scale), got " + std::to_string(zlib_level));
  if (zlib_level == 1) return base;
  const int from = base.deflater == PngDeflater::kLibdeflate ? base.level : 1;
  base.deflater = PngDeflater::kLibdeflate;
  base.level = zlib_level == 0 ? 0 : from + (12 - from) * (zlib_level - 1) / 8;
  return base;
}

namespace {

// One compressor per thread and level: libdeflate's compressors are not shared between threads, and
// allocating one per image costs more than compressing a mask.
libdeflate_compressor* Compressor(int level) {
  struct Cache {
    std::array<libdeflate_compressor*, 13> compressors{};
    ~Cache() {
      for (libdeflate_compressor* c : compressors)
        if (c) libdeflate_free_compressor(c);
    }
  };
  thread_local Cache cache;
  libdeflate_compressor*& c = cache.compressors[static_cast<size_t>(level)];
  if (!c) c = libdeflate_alloc_compressor(level);
  if (!c) throw std::bad_alloc();
  return c;
}

// Debian's ISA-L returns from its AVX-512 kernels (isal_deflate_icf_body_hash_hist_04 and others) with
// the upper halves of the vector registers dirty. Until a vzeroupper, every SSE instruction on that
// thread pays for merging them: the renderer's SSE code ran slower on a thread that had encoded a PNG,
// and a 640x480 DepthToPngValues took 1.4 ms there instead of 0.25 ms.
#if defined(__x86_64__)
__attribute__((target("avx"))) void ZeroUpper() { _mm256_zeroupper(); }
void ClearUpperVectorState() {
  static const bool avx = __builtin_cpu_supports("avx");
  if (avx) ZeroUpper();
}
#else
void ClearUpperVectorState() {}
#endif

// ISA-L's stateless compression of `in` into a zlib stream at `out` (room for `capacity` bytes);
// returns the bytes written. The level's working buffer is kept per thread.
size_t IsalZlibCompress(int level, const uint8_t* in, size_t size, uint8_t* out, size_t capacity) {
  static constexpr uint32_t kBufferSizes[] = {ISAL_DEF_LVL0_DEFAULT, ISAL_DEF_LVL1_DEFAULT, ISAL_DEF_LVL2_DEFAULT,
                                              ISAL_DEF_LVL3_DEFAULT};
  thread_local std::array<std::vector<uint8_t>, 4> buffers;
  std::vector<uint8_t>& buffer = buffers[static_cast<size_t>(level)];
  buffer.resize(kBufferSizes[level]);
  DOE_CHECK(size <= UINT32_MAX && capacity <= UINT32_MAX, "ISA-L takes images below 4 GB");
  // Zeroed first: isal_deflate_stateless_init leaves fields that the compression reads (hist_bits,
  // the window size, where 0 is the default). With whatever the stack held there, the same pixels
  // came out as other bytes (and sizes) from run to run: a dataset's bytes depended on which thread
  // had encoded what before (PngWriter.BytesDoNotDependOnTheImagesEncodedBefore).
  isal_zstream stream;
  std::memset(&stream, 0, sizeof(stream));
  isal_deflate_stateless_init(&stream);
  stream.level = static_cast<uint32_t>(level);
  stream.level_buf = buffer.data();
  stream.level_buf_size = static_cast<uint32_t>(buffer.size());
  stream.gzip_flag = IGZIP_ZLIB;
  stream.flush = NO_FLUSH;
  stream.end_of_stream = 1;
  stream.next_in = const_cast<uint8_t*>(in);  // ISA-L's interface is not const; it does not write there
  stream.avail_in = static_cast<uint32_t>(size);
  stream.next_out = out;
  stream.avail_out = static_cast<uint32_t>(capacity);
  const int status = isal_deflate_stateless(&stream);
  ClearUpperVectorState();
  DOE_CHECK(status == COMP_OK, "ISA-L compressed the scanlines (status " + std::to_string(status) + ")");
  return stream.total_out;
}

// Appends a chunk of `type` whose `size` data bytes are already at the end of `png` (after the room
// left for the length and type), then its CRC over type and data.
void CloseChunk(std::vector<uint8_t>& png, size_t start, const char* type, size_t size) {
  png::WriteBe32(&png[start], static_cast<uint32_t>(size));
  std::memcpy(&png[start + 4], type, 4);
  const uint32_t crc = libdeflate_crc32(0, &png[start + 4], 4 + size);
  png.resize(start + 8 + size + 4);
  png::WriteBe32(&png[start + 8 + size], crc);
}

// Row y of the image in PNG's byte order: RGB from BGR, 16-bit values big-endian.
void RawRow(const cv::Mat& image, int y, uint8_t* out) {
  const int n = image.cols;
  switch (image.type()) {
    case CV_8UC1:
      std::memcpy(out, image.ptr<uint8_t>(y), static_cast<size_t>(n));
      break;
    case CV_8UC3: {
      const uint8_t* in = image.ptr<uint8_t>(y);
      for (int x = 0; x < n; ++x, in += 3, out += 3) out[0] = in[2], out[1] = in[1], out[2] = in[0];
      break;
    }
    default: {  // CV_16UC1
      const uint16_t* in = image.ptr<uint16_t>(y);
      for (int x = 0; x < n; ++x, out += 2) out[0] = static_cast<uint8_t>(in[x] >> 8), out[1] = static_cast<uint8_t>(in[x]);
      break;
    }
  }
}

// Filters one raw row (`prior`: the row above, zeros for the first) into `out` (n bytes, after the
// filter-type byte that the caller writes).
void FilterRow(PngFilter filter, const uint8_t* row, const uint8_t* prior, size_t n, size_t bpp, uint8_t* out) {
  switch (filter) {
    case PngFilter::kNone:
      std::memcpy(out, row, n);
      break;
    // The first pixel has no left neighbour (a = c = 0); the loops over the rest have no branch, so
    // that the compiler vectorises them (they read only the raw rows, never their own output).
    case PngFilter::kSub: {
      const size_t head = std::min(bpp, n);
      std::memcpy(out, row, head);
      for (size_t i = head; i < n; ++i) out[i] = static_cast<uint8_t>(row[i] - row[i - bpp]);
      break;
    }
    case PngFilter::kUp:
      for (size_t i = 0; i < n; ++i) out[i] = static_cast<uint8_t>(row[i] - prior[i]);
      break;
    case PngFilter::kAverage: {
      const size_t head = std::min(bpp, n);
      for (size_t i = 0; i < head; ++i) out[i] = static_cast<uint8_t>(row[i] - (prior[i] >> 1));
      for (size_t i = head; i < n; ++i) out[i] = static_cast<uint8_t>(row[i] - ((row[i - bpp] + prior[i]) >> 1));
      break;
    }
    case PngFilter::kPaeth: {
      const size_t head = std::min(bpp, n);
      for (size_t i = 0; i < head; ++i) out[i] = static_cast<uint8_t>(row[i] - prior[i]);  // Paeth(0, b, 0) = b
      for (size_t i = head; i < n; ++i)
        out[i] = static_cast<uint8_t>(row[i] - png::Paeth(row[i - bpp], prior[i], prior[i - bpp]));
      break;
    }
  }
}

// EncodePng into `png`, with `filtered` for the filtered scanlines: both are resized, not freed, so a
// caller that keeps them (WritePng, per thread) reuses their pages from image to image.
void EncodePngInto(const cv::Mat& image, const PngEncoding& encoding, std::vector<uint8_t>& filtered,
                   std::vector<uint8_t>& png) {
  encoding.Check();
  const int type = image.type();
  if (image.empty() || image.dims != 2 || (type != CV_8UC1 && type != CV_8UC3 && type != CV_16UC1))
    throw InputError("PNG: can encode 8-bit grey, 8-bit BGR or 16-bit grey images, not type " + std::to_string(type) +
                     " of " + std::to_string(image.cols) + "x" + std::to_string(image.rows));
  const size_t bpp = image.elemSize(), row_bytes = bpp * static_cast<size_t>(image.cols);
  const size_t rows = static_cast<size_t>(image.rows);

  // The filtered scanlines, each a filter-type byte and the filtered row.
  filtered.resize(rows * (row_bytes + 1));
  std::vector<uint8_t> raw[2] = {std::vector<uint8_t>(row_bytes, 0), std::vector<uint8_t>(row_bytes, 0)};
  for (size_t y = 0; y < rows; ++y) {
    std::vector<uint8_t>& row = raw[y % 2];
    const std::vector<uint8_t>& prior = raw[(y + 1) % 2];  // zeros before the first row
    RawRow(image, static_cast<int>(y), row.data());
    uint8_t* out = &filtered[y * (row_bytes + 1)];
    out[0] = static_cast<uint8_t>(encoding.filter);
    FilterRow(encoding.filter, row.data(), prior.data(), row_bytes, bpp, out + 1);
  }

  // libdeflate's bound holds ISA-L's output too: both fall back to stored blocks, and ISA-L's are at
  // most 64 KB (5 bytes of header each, against libdeflate's bound of 5 per 10 KB and more).
  libdeflate_compressor* compressor = Compressor(encoding.deflater == PngDeflater::kLibdeflate ? encoding.level : 0);
  const size_t bound = libdeflate_zlib_compress_bound(compressor, filtered.size()) + 64;
  png.resize(8 + (12 + 13) + (12 + bound) + 12);
  std::memcpy(png.data(), png::kSignature, 8);
  // IHDR: width, height, bit depth, colour type (0 grey, 2 RGB), compression, filter, interlace.
  size_t at = 8;
  uint8_t* ihdr = &png[at + 8];
  png::WriteBe32(ihdr, static_cast<uint32_t>(image.cols));
  png::WriteBe32(ihdr + 4, static_cast<uint32_t>(image.rows));
  ihdr[8] = type == CV_16UC1 ? 16 : 8;
  ihdr[9] = type == CV_8UC3 ? 2 : 0;
  ihdr[10] = ihdr[11] = ihdr[12] = 0;
  CloseChunk(png, at, "IHDR", 13);
  at = png.size();
  png.resize(at + 8 + bound + 12);
  const size_t compressed =
      encoding.deflater == PngDeflater::kIsal
          ? IsalZlibCompress(encoding.level, filtered.data(), filtered.size(), &png[at + 8], bound)
          : libdeflate_zlib_compress(compressor, filtered.data(), filtered.size(), &png[at + 8], bound);
  DOE_CHECK(compressed > 0, "the bound holds the compressed scanlines");
  CloseChunk(png, at, "IDAT", compressed);
  at = png.size();
  png.resize(at + 12);
  CloseChunk(png, at, "IEND", 0);
}

}  // namespace

std::vector<uint8_t> EncodePng(const cv::Mat& image, const PngEncoding& encoding) {
  std::vector<uint8_t> filtered, png;
  EncodePngInto(image, encoding, filtered, png);
  return png;
}

void WritePng(const std::filesystem::path& path, const cv::Mat& image, const PngEncoding& encoding) {
  thread_local std::vector<uint8_t> filtered, png;
  EncodePngInto(image, encoding, filtered, png);
  std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(path.c_str(), "wb"), &std::fclose);
  bool ok = file && std::fwrite(png.data(), 1, png.size(), file.get()) == png.size();
  ok = file && std::fclose(file.release()) == 0 && ok;
  if (!ok) throw InputError(path.string() + ": cannot write image: " + WriteFailureReason(path));
}

}  // namespace doe
