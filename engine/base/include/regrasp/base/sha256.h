// SHA-256 (FIPS 180-4, computed by Nettle), for the scene_sha256 column of batch summaries and
// the experiment files: the identity of a file's bytes, so a rerun can tell an unchanged file from
// an edited one.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace regrasp::base {

/// SHA-256 of `bytes`, as 64 lower-case hex digits.
std::string Sha256Hex(std::string_view bytes);

/// Sha256Hex of a file's bytes. Throws InputError "<file>: cannot read: <reason>".
std::string FileSha256Hex(const std::filesystem::path& file);

}  // namespace regrasp::base
