// An output folder that appears only when complete: work goes into a hidden ".NAME.partial-PID"
// folder beside it, renamed into place by Commit(); destroyed without Commit() (an error, an
// interrupt) the partial folder is removed, so nothing that looks complete is left behind. A process
// killed outright (SIGKILL) leaves its partial folder; the next OutputFolder for the same path removes
// it once that process is gone.
#pragma once

#include <filesystem>

namespace doe {

class OutputFolder {
 public:
  // Refuses (InputError) an existing `final_path` unless `force`; creates the partial folder.
  OutputFolder(const std::filesystem::path& final_path, bool force);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  // Where to write meanwhile.
  const std::filesystem::path& path() const { return partial_; }
  // Creates a subfolder of path() (InputError naming it if that fails) and returns it.
  std::filesystem::path Subfolder(const std::string& name) const;
  // Replaces final_path (if forced) by the partial folder.
  void Commit();

 private:
  std::filesystem::path final_, partial_;
  bool committed_ = false;
};

}  // namespace doe
