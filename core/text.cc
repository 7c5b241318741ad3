#include "core/text.h"

#include <cerrno>
#include <cmath>
#include <charconv>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

#include <unistd.h>

#include "core/error.h"

namespace doe {

namespace {

std::string Bytes(uintmax_t n) {
  char buf[32];
  if (n >= (uintmax_t{1} << 30)) std::snprintf(buf, sizeof(buf), "%.1f GB", static_cast<double>(n) / (1 << 30));
  else if (n >= (uintmax_t{1} << 20)) std::snprintf(buf, sizeof(buf), "%.1f MB", static_cast<double>(n) / (1 << 20));
  else std::snprintf(buf, sizeof(buf), "%ju bytes", n);
  return buf;
}

}  // namespace

void CheckFileSize(const std::filesystem::path& path, uintmax_t max_bytes, const std::string& what) {
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes)
    throw InputError(path.string() + ": " + Bytes(size) + ", more than the " + Bytes(max_bytes) + " accepted for " +
                     what);
}

std::string ReadTextFile(const std::filesystem::path& path, uintmax_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path.string() + ": no such file");
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path.string() + ": is a folder, expected a file");
  CheckFileSize(path, max_bytes, "a text input");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": read error");
  return std::move(buffer).str();
}

std::vector<TextLine> SplitDataLines(std::string_view text) {
  std::vector<TextLine> lines;
  int number = 0;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++number;
    if (line.empty() || line.front() == '#') continue;
    TextLine parsed;
    parsed.number = number;
    size_t i = 0;
    while (i < line.size()) {
      auto is_separator = [](char c) {
        return c == ' ' || c == '\t' || c == ',' || c == '\r' || c == '\v' || c == '\f';
      };
      while (i < line.size() && is_separator(line[i])) ++i;
      size_t field_start = i;
      while (i < line.size() && !is_separator(line[i])) ++i;
      if (i > field_start) parsed.fields.push_back(line.substr(field_start, i - field_start));
    }
    if (!parsed.fields.empty()) lines.push_back(std::move(parsed));
  }
  return lines;
}

std::optional<double> ParseDouble(std::string_view field) {
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  if (field.empty()) return std::nullopt;
  double value = 0.0;
  const char* end = field.data() + field.size();
  auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (ec == std::errc::result_out_of_range) {
    // Overflow or underflow: keep the behaviour of strtod (inf or 0) so the caller can judge it.
    value = std::strtod(std::string(field).c_str(), nullptr);
    return value;
  }
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

std::string TrimEnd(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.remove_suffix(1);
  return std::string(text);
}

uint64_t Fnv1a64(std::string_view text) {
  uint64_t h = 14695981039346656037ull;  // the FNV offset basis
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

std::string FormatNumber(float value) {
  if (std::isnan(value) || std::isinf(value)) return FormatNumber(static_cast<double>(value));
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  return ec == std::errc() ? std::string(buf, end) : std::string("?");
}

std::string WriteFailureReason(const std::filesystem::path& path) {
  const int error = errno;
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) return "the folder " + folder.string() + " does not exist";
  const std::filesystem::space_info space = std::filesystem::space(folder, ec);
  // Below 1 MB free counts as full: a failed PNG or text write needs more than what is left.
  if (error == ENOSPC || error == EDQUOT || (!ec && space.available < (1u << 20)))
    return "no space left on the device (" + std::to_string(ec ? 0 : space.available / 1024) + " kB free)";
  if (::access(folder.c_str(), W_OK) != 0) return "the folder " + folder.string() + " is not writable";
  return error ? std::strerror(error) : "unknown reason";
}

void WriteTextFileAtomic(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  const std::filesystem::path temporary =
      folder / ("." + path.filename().string() + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string() + ": cannot write: " + WriteFailureReason(temporary));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      const std::string reason = WriteFailureReason(temporary);
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw InputError(path.string() + ": write failed: " + reason);
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw InputError(path.string() + ": cannot replace file: " + ec.message());
  }
}

}  // namespace doe
