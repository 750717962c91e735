#pragma once

// The library names option fields in its errors ("basis.coarse_level must be 0..12"); a front end
// (the command line, Python) shows the name its user typed instead.

#include <functional>
#include <string>

namespace wavefit::core {

/// `message` with every whole name (a run of letters, digits, '_' and '.') passed through
/// `rename`, which returns it unchanged when it is not a field.
std::string RenameFields(const std::string& message, const std::function<std::string(const std::string&)>& rename);

}  // namespace wavefit::core
