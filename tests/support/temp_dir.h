// A fresh temporary directory for one test, removed with everything in it (its modes
// restored first, for the tests that make it unwritable) when the object goes.
#ifndef PKBARRIER_TESTS_SUPPORT_TEMP_DIR_H_
#define PKBARRIER_TESTS_SUPPORT_TEMP_DIR_H_

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace pkbarrier::testing {

class TempDir {
 public:
  // Under $TMPDIR (or /tmp), named `prefix` and six random characters.
  explicit TempDir(const std::string& prefix = "pkb_test_") {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
    path_ = pattern;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    namespace fs = std::filesystem;
    std::error_code ignored;
    for (const auto& entry : fs::recursive_directory_iterator(path_, ignored)) {
      fs::permissions(entry.path(), fs::perms::owner_all, fs::perm_options::add, ignored);
    }
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ignored);
    fs::remove_all(path_, ignored);
  }
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_SUPPORT_TEMP_DIR_H_
