// Internal: SHA-256 (FIPS 180-4) of bytes and of a file, as lower-case hex: what a gain file
// records of the URDF its gains were tuned for (no OpenSSL is linked).
#pragma once

#include <string>
#include <string_view>

namespace sltune::io::detail {

/// The SHA-256 digest of `bytes`, 64 lower-case hex digits.
std::string sha256_hex(std::string_view bytes);

/// The SHA-256 of the file at `path` (its bytes as they are); ConfigError naming it when it
/// cannot be read.
std::string file_sha256(const std::string& path);

}  // namespace sltune::io::detail
