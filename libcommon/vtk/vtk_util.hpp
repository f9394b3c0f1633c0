// Internal helpers of the VTK modules: atomic publishing of a finished
// temporary file, and VTK error messages turned into one-line lsc::Errors.
#pragma once
#include <string>

class vtkObject;

namespace lsc::viz {

// "<path>.tmp.<pid>".
std::string temp_name(const std::string& path);
// fsyncs the finished temporary `tmp` and renames it onto `path`; on failure
// removes tmp and throws lsc::Error.
void publish(const std::string& tmp, const std::string& path);

// Observes ErrorEvent of `obj` while alive: VTK then prints nothing and the
// first message is kept, cut to one line.
class ErrorCatcher {
 public:
  explicit ErrorCatcher(vtkObject* obj);
  ~ErrorCatcher();
  ErrorCatcher(const ErrorCatcher&) = delete;
  ErrorCatcher& operator=(const ErrorCatcher&) = delete;
  const std::string& message() const { return message_; }

 private:
  vtkObject* obj_;
  unsigned long tag_ = 0;
  std::string message_;
};

}  // namespace lsc::viz
