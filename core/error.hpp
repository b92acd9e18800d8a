// Errors are exceptions that carry their context; the CLI catches them once.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace meshlm {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A token sequence that no mesh corresponds to; `position` is the index of
// the first offending token (or the sequence length when it ends too early).
class DecodeError : public Error {
 public:
  DecodeError(std::size_t position, const std::string& reason)
      : Error("token " + std::to_string(position) + ": " + reason), position_(position), reason_(reason) {}
  std::size_t position() const { return position_; }
  const std::string& reason() const { return reason_; }

 private:
  std::size_t position_;
  std::string reason_;
};

}  // namespace meshlm

// Throws meshlm::Error with a streamed message when `cond` is false. The
// source location goes last: users read the message, developers the location.
#define MESHLM_CHECK(cond, msg)                                                     \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::ostringstream meshlm_check_stream_;                                      \
      meshlm_check_stream_ << msg << " [" << __FILE__ << ":" << __LINE__ << "]";    \
      throw ::meshlm::Error(meshlm_check_stream_.str());                            \
    }                                                                               \
  } while (0)

#define MESHLM_FAIL(msg) MESHLM_CHECK(false, msg)
