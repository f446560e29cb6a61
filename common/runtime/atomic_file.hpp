#pragma once
/// Files that are either wholly the old or wholly the new content, even across a crash: written to a
/// temporary file in the same folder, fsynced, renamed over the target, and the folder fsynced.

#include <string>

namespace daisy::runtime {

/// Writes `text` to `path` atomically. Returns an empty string on success, else what failed (with the
/// path and errno's text); the temporary file is removed on failure.
std::string writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace daisy::runtime
