#pragma once
#include <string>
namespace graspmap::io {
// Hex SHA-256 of a file's bytes (OpenSSL); throws naming the file on error.
std::string file_sha256(const std::string& path);
// Hex SHA-256 of a string.
std::string string_sha256(const std::string& text);
}  // namespace graspmap::io
