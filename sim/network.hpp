#pragma once
// Road networks for scenarios: generated with netgenerate, converted from plain XML with
// netconvert, or a ready .net.xml. Generated networks are cached by a content hash of
// the generator, its arguments and its inputs, so repeated runs don't regenerate.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/config/scenario.hpp"

namespace ogm::sim {

/// The network cache folder: $OGM_CACHE_DIR/nets if set, else
/// ${XDG_CACHE_HOME:-~/.cache}/ogmsim/nets. Created on demand.
std::filesystem::path networkCacheDir();

/// The generator command line (program first) for a generated or plain network, without
/// the output option. Empty for NetworkKind::kFile. `seed` is used by random networks only.
std::vector<std::string> networkCommand(const core::NetworkConfig& net, std::uint64_t seed);

/// 64-bit FNV-1a content hash of a generator command and its input files, as 16 hex digits.
std::string networkHash(const core::NetworkConfig& net, std::uint64_t seed);

/// The .net.xml for `net`: the file itself for kFile (which must exist), otherwise the cached
/// (or newly generated) network. Generation writes to a temporary name and renames, so
/// concurrent processes never see a half-written network. Throws core::Error naming the tool
/// and its first error line if generation fails.
std::filesystem::path buildNetwork(const core::NetworkConfig& net, std::uint64_t seed);

}  // namespace ogm::sim
