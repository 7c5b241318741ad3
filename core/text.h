// Reading and writing the line-oriented text formats of TUM RGB-D (rgb.txt, depth.txt,
// groundtruth.txt, trajectories). Follows the benchmark's own reader: a line whose first character
// is '#' is a comment, fields are separated by spaces, tabs or commas, blank lines are ignored.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace doe {

// One non-comment, non-blank line of a text file, split into fields (views into the file's text).
struct TextLine {
  int number = 0;  // 1-based line number in the file
  std::vector<std::string_view> fields;
};

// Throws InputError "<path>: 2.0 GB, more than the 1.0 GB accepted for <what>" when the file is larger
// than `max_bytes`: checked before anything is read or allocated.
void CheckFileSize(const std::filesystem::path& path, uintmax_t max_bytes, const std::string& what);

// Text inputs (trajectories, lists, detections, manifests) larger than this are refused unread: a
// 30-minute TUM ground truth is about 3 MB.
inline constexpr uintmax_t kMaxTextFileBytes = uintmax_t{1} << 30;

// Reads a whole file. Throws InputError naming the path if it is missing, unreadable or larger than
// `max_bytes`.
std::string ReadTextFile(const std::filesystem::path& path, uintmax_t max_bytes = kMaxTextFileBytes);

// Splits text into data lines as described above. The returned views point into `text`.
std::vector<TextLine> SplitDataLines(std::string_view text);

// Parses a whole field as a double ("1.5", "-2e-3", "+4", "nan", "inf"); nullopt if the field is
// not a number or has trailing characters.
std::optional<double> ParseDouble(std::string_view field);

// A number as every message prints it: the shortest text that reads back to the same double ("0.5",
// "1e+300", "nan", "-inf"), so a message never shows "0.500000" for 0.5 or hides a tiny value as 0.
std::string FormatNumber(double value);
// The same for a float, shortest as a float reads back ("0.3", not 0.3f's double 0.30000001192092896).
std::string FormatNumber(float value);

// `text` without the line breaks and spaces at its end (what a command printed, a file's last line).
std::string TrimEnd(std::string_view text);

// FNV-1a, 64 bit: a fast, stable hash of text for fingerprints and names (not cryptographic).
uint64_t Fnv1a64(std::string_view text);

// Why writing `path` failed, for a message: "no space left on the device (12 kB free)", "the folder
// ... is not writable", "the folder ... does not exist", or the system's reason. Call right after the
// failure (it reads errno).
std::string WriteFailureReason(const std::filesystem::path& path);

// Writes `content` to `path` through a temporary file in the same folder and a rename, so a reader
// never sees a half-written file. Throws InputError if the folder is not writable.
void WriteTextFileAtomic(const std::filesystem::path& path, std::string_view content);

}  // namespace doe
