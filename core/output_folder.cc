#include "core/output_folder.h"

#include <unistd.h>

#include <system_error>

#include "core/error.h"

namespace doe {

OutputFolder::OutputFolder(const std::filesystem::path& final_path, bool force) {
  std::error_code ec;
  final_ = std::filesystem::absolute(final_path, ec);
  if (std::filesystem::exists(final_, ec) && !force)
    throw InputError(final_.string() + ": exists (use --force to replace it)");
  partial_ = final_.parent_path() / ("." + final_.filename().string() + ".partial-" + std::to_string(::getpid()));
  std::filesystem::remove_all(partial_, ec);
  std::filesystem::create_directories(partial_, ec);
  if (ec) throw InputError(partial_.string() + ": cannot create folder: " + ec.message());
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::remove_all(partial_, ec);
}

std::filesystem::path OutputFolder::Subfolder(const std::string& name) const {
  const std::filesystem::path sub = partial_ / name;
  std::error_code ec;
  std::filesystem::create_directories(sub, ec);
  if (ec) throw InputError(sub.string() + ": cannot create folder: " + ec.message());
  return sub;
}

void OutputFolder::Commit() {
  std::error_code ec;
  if (std::filesystem::exists(final_, ec)) std::filesystem::remove_all(final_, ec);
  std::filesystem::rename(partial_, final_, ec);
  if (ec) throw InputError(final_.string() + ": cannot move the finished output into place: " + ec.message());
  committed_ = true;
}

}  // namespace doe
