#include "libcommon/vtk/vtk_util.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkObject.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "libcommon/base/output_claim.hpp"
#include "libcommon/base/types.hpp"

namespace fs = std::filesystem;

namespace lsc::viz {

std::string temp_name(const std::string& path) {
  return output_target(path) + ".tmp." + std::to_string(::getpid());
}

ErrorCatcher::ErrorCatcher(vtkObject* obj) : obj_(obj) {
  auto cb = vtkSmartPointer<vtkCallbackCommand>::New();
  cb->SetClientData(this);
  cb->SetCallback([](vtkObject*, unsigned long, void* self, void* msg) {
    // VTK's message is "ERROR: In <file>, line <n>\n<class> (<ptr>): <text>\n\n":
    // keep the text after the last "): " on one line.
    std::string m = msg ? static_cast<const char*>(msg) : "unknown VTK error";
    const auto p = m.rfind("): ");
    if (p != std::string::npos) m = m.substr(p + 3);
    std::replace(m.begin(), m.end(), '\n', ' ');
    while (!m.empty() && m.back() == ' ') m.pop_back();
    auto* c = static_cast<ErrorCatcher*>(self);
    if (c->message_.empty()) c->message_ = m;
  });
  tag_ = obj->AddObserver(vtkCommand::ErrorEvent, cb);
}

ErrorCatcher::~ErrorCatcher() { obj_->RemoveObserver(tag_); }

// Flushes a finished temporary to disk and renames it onto `path`.
void publish(const std::string& tmp, const std::string& path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error(path + ": cannot flush the temporary file " + tmp);
  }
  ::close(fd);
  std::error_code ec;
  fs::rename(tmp, output_target(path), ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path + ": cannot rename the temporary file onto it (" + ec.message() + ")");
  }
}

}  // namespace lsc::viz
