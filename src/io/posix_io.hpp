// Internal: the POSIX write the io layer's durable files share.
#pragma once

#include <cstddef>

namespace sltune::io::detail {

/// Writes all of `data` to `fd`, retrying short writes and EINTR; false with errno set on failure.
bool write_all(int fd, const char* data, std::size_t size);

}  // namespace sltune::io::detail
