#include "tools/cli/batch/manifest.h"

#include <fnmatch.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>
#include <system_error>

#include "core/io/read_file.h"
#include "core/io/csv.h"

namespace wavefit::tools::batch {
namespace {

bool IsIdChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '-';
}

// Clip ids name folders: no separators, nothing hidden, nothing the shell or a CSV cell would
// change.
bool IsValidClipId(const std::string& id) {
  if (id.empty() || id[0] == '.') return false;
  return std::all_of(id.begin(), id.end(), IsIdChar);
}

std::string SanitizeId(const std::string& text) {
  std::string id = text;
  for (char& c : id) {
    if (!IsIdChar(c)) c = '_';
  }
  while (!id.empty() && id[0] == '.') id[0] = '_';
  return id;
}

std::string WithoutExtension(const std::string& name) {
  const size_t slash = name.rfind('/');
  const size_t dot = name.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash) || dot == 0 ||
      (slash != std::string::npos && dot == slash + 1)) {
    return name;
  }
  return name.substr(0, dot);
}

std::string BaseName(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string Resolve(const std::string& base_dir, const std::string& path) {
  if (path.empty() || path[0] == '/' || base_dir.empty() || base_dir == ".") return path;
  return base_dir + (base_dir.back() == '/' ? "" : "/") + path;
}

std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream stream(path);
  while (std::getline(stream, part, '/')) {
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

bool MatchParts(const std::vector<std::string>& pattern, size_t p, const std::vector<std::string>& path, size_t i) {
  if (p == pattern.size()) return i == path.size();
  if (pattern[p] == "**") {
    // Zero or more folders; like a shell's globstar it does not enter hidden folders.
    for (size_t j = i; j <= path.size(); ++j) {
      if (MatchParts(pattern, p + 1, path, j)) return true;
      if (j < path.size() && path[j][0] == '.') break;
    }
    return false;
  }
  if (i == path.size()) return false;
  if (::fnmatch(pattern[p].c_str(), path[i].c_str(), FNM_PERIOD) != 0) return false;
  return MatchParts(pattern, p + 1, path, i + 1);
}

bool HasWildcard(const std::string& part) { return part.find_first_of("*?[") != std::string::npos; }

// The leading components of `pattern` without wildcards: where the walk starts.
std::string GlobRoot(const std::string& pattern) {
  const std::vector<std::string> parts = SplitPath(pattern);
  std::string root = !pattern.empty() && pattern[0] == '/' ? "/" : "";
  for (size_t i = 0; i + 1 < parts.size() && !HasWildcard(parts[i]); ++i) {
    root += (root.empty() || root == "/" ? "" : "/") + parts[i];
  }
  return root.empty() ? "." : root;
}

// The manifest's columns (index in the header, -1 when absent).
struct ManifestColumns {
  int markers = -1, clip = -1, flagfile = -1, flags = -1;
};

// The header line. False with `message` (to be prefixed with the file and line) on an unknown or
// repeated column or a missing 'markers' column.
bool ParseHeader(const std::vector<std::string>& header, ManifestColumns* columns, std::string* message) {
  for (size_t c = 0; c < header.size(); ++c) {
    int* column = header[c] == "markers"    ? &columns->markers
                  : header[c] == "clip"     ? &columns->clip
                  : header[c] == "flagfile" ? &columns->flagfile
                  : header[c] == "flags"    ? &columns->flags
                                            : nullptr;
    if (column == nullptr) {
      *message = "unknown column '" + header[c] + "' (columns: clip, markers, flagfile, flags)";
      return false;
    }
    if (*column >= 0) {
      *message = "column '" + header[c] + "' appears twice";
      return false;
    }
    *column = static_cast<int>(c);
  }
  if (columns->markers < 0) {
    *message = "no 'markers' column in the header (columns: clip, markers, flagfile, flags)";
    return false;
  }
  return true;
}

// The 'flags' field: words starting with '--', none of the flags batch sets itself.
bool ParseFlags(const std::string& field, std::vector<std::string>* flags, std::string* message) {
  std::istringstream words(field);
  std::string flag;
  while (words >> flag) {
    if (flag.size() < 3 || flag.compare(0, 2, "--") != 0) {
      *message = "flag '" + flag + "' does not start with '--' (flags are separated by spaces)";
      return false;
    }
    const std::string name = flag.substr(2, flag.find('=') - 2);
    if (name == "out" || name == "markers") {
      *message = "flag --" + name + " is set by wavefit batch (use the 'markers' column; outputs go to --out/CLIP)";
      return false;
    }
    flags->push_back(flag);
  }
  return true;
}

// One clip's row (fields already padded to the header's width): its markers file, clip id (given,
// or made from the markers file's name), flagfile and flags.
bool ParseRow(const std::vector<std::string>& fields,
              const ManifestColumns& columns,
              const std::string& base_dir,
              ManifestRow* row,
              std::string* message) {
  const std::string& markers = fields[columns.markers];
  if (markers.empty()) {
    *message = "empty 'markers' field";
    return false;
  }
  row->markers = Resolve(base_dir, markers);
  if (columns.clip >= 0 && !fields[columns.clip].empty()) {
    row->clip = fields[columns.clip];
    if (!IsValidClipId(row->clip)) {
      *message = "clip id '" + row->clip + "' may hold only letters, digits, '.', '_' and '-', not starting with '.'";
      return false;
    }
  } else {
    row->clip = SanitizeId(WithoutExtension(BaseName(markers)));
    if (!IsValidClipId(row->clip)) {
      *message = "no clip id can be made from markers file '" + markers + "'; add a 'clip' column";
      return false;
    }
  }
  if (columns.flagfile >= 0 && !fields[columns.flagfile].empty()) {
    row->flagfile = Resolve(base_dir, fields[columns.flagfile]);
  }
  return columns.flags < 0 || ParseFlags(fields[columns.flags], &row->flags, message);
}

}  // namespace

bool ParseManifest(const std::string& text,
                   const std::string& path,
                   const std::string& base_dir,
                   Manifest* manifest,
                   std::string* error) {
  manifest->path = path;
  manifest->rows.clear();
  std::istringstream stream(text);
  std::string line;
  int line_number = 0;
  std::vector<std::string> header;
  ManifestColumns columns;
  std::map<std::string, int> first_line_of_clip;
  auto at = [&](const std::string& message) { return path + ":" + std::to_string(line_number) + ": " + message; };
  std::string message;
  while (std::getline(stream, line)) {
    ++line_number;
    const std::string trimmed = io::Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    std::vector<std::string> fields = io::SplitAndTrim(trimmed, ',');
    if (header.empty()) {
      header = fields;
      if (!ParseHeader(header, &columns, &message)) {
        *error = at(message);
        return false;
      }
      continue;
    }
    if (fields.size() > header.size()) {
      *error = at(std::to_string(fields.size()) + " fields, but the header has " + std::to_string(header.size()));
      return false;
    }
    fields.resize(header.size());
    ManifestRow row;
    row.index = static_cast<int>(manifest->rows.size());
    row.line = line_number;
    if (!ParseRow(fields, columns, base_dir, &row, &message)) {
      *error = at(message);
      return false;
    }
    const auto [first, inserted] = first_line_of_clip.emplace(row.clip, line_number);
    if (!inserted) {
      *error = at("duplicate clip id '" + row.clip + "' (also on line " + std::to_string(first->second) +
                  "); give the rows distinct ids in a 'clip' column");
      return false;
    }
    manifest->rows.push_back(std::move(row));
  }
  if (header.empty()) {
    *error = path + ": empty manifest, no header line (e.g. 'clip,markers,flagfile,flags')";
    return false;
  }
  if (manifest->rows.empty()) {
    *error = path + ": no clips, only a header";
    return false;
  }
  return true;
}

bool CheckManifestFiles(const Manifest& manifest, std::string* error) {
  for (const ManifestRow& row : manifest.rows) {
    const std::string where = manifest.path + (row.line > 0 ? ":" + std::to_string(row.line) : "") + ": ";
    for (const auto& [what, file] : {std::pair<const char*, const std::string&>{"markers", row.markers},
                                     std::pair<const char*, const std::string&>{"flagfile", row.flagfile}}) {
      if (file.empty()) continue;
      struct stat st;
      if (::stat(file.c_str(), &st) != 0) {
        *error = where + what + " file '" + file + "' does not exist";
        return false;
      }
      if (!S_ISREG(st.st_mode)) {
        *error = where + what + " file '" + file + "' is not a regular file";
        return false;
      }
    }
  }
  return true;
}

bool ReadManifest(const std::string& path, Manifest* manifest, std::string* error) {
  std::string text;
  if (!io::ReadTextFile(path, &text, error, "the manifest")) return false;
  const size_t slash = path.rfind('/');
  const std::string base_dir = slash == std::string::npos ? "." : path.substr(0, slash == 0 ? 1 : slash);
  return ParseManifest(text, path, base_dir, manifest, error) && CheckManifestFiles(*manifest, error);
}

bool MatchGlob(const std::string& pattern, const std::string& path) {
  if (pattern.empty() || path.empty()) return false;
  if ((pattern[0] == '/') != (path[0] == '/')) return false;
  return MatchParts(SplitPath(pattern), 0, SplitPath(path), 0);
}

std::string ClipIdFromGlobPath(const std::string& root, const std::string& path) {
  std::string relative = path;
  if (root != "." && path.compare(0, root.size(), root) == 0) {
    relative = path.substr(root.size());
    while (!relative.empty() && relative[0] == '/') relative.erase(0, 1);
  }
  return SanitizeId(WithoutExtension(relative));
}

bool MakeManifestFromGlob(const std::string& pattern,
                          const std::string& flagfile,
                          Manifest* manifest,
                          std::string* error) {
  manifest->path = pattern;
  manifest->rows.clear();
  const std::string root = GlobRoot(pattern);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    *error = pattern + ": folder '" + root + "' does not exist";
    return false;
  }
  std::vector<std::string> paths;
  for (fs::recursive_directory_iterator it(root, fs::directory_options::skip_permission_denied, ec), end;
       !ec && it != end; it.increment(ec)) {
    std::string path = it->path().generic_string();
    if (root == "." && path.compare(0, 2, "./") == 0 && pattern.compare(0, 2, "./") != 0) path.erase(0, 2);
    std::error_code type_ec;
    if (it->is_directory(type_ec)) {
      // Hidden folders are entered only when the pattern names one.
      if (BaseName(path)[0] == '.' && pattern.find("/.") == std::string::npos) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file(type_ec) && MatchGlob(pattern, path)) paths.push_back(path);
  }
  if (ec) {
    *error = pattern + ": cannot list '" + root + "': " + ec.message();
    return false;
  }
  if (paths.empty()) {
    *error = pattern + ": no file matches";
    return false;
  }
  std::sort(paths.begin(), paths.end());
  std::map<std::string, std::string> path_of_clip;
  for (const std::string& path : paths) {
    ManifestRow row;
    row.index = static_cast<int>(manifest->rows.size());
    row.markers = path;
    row.flagfile = flagfile;
    row.clip = ClipIdFromGlobPath(root, path);
    if (!IsValidClipId(row.clip)) {
      *error = pattern + ": no clip id can be made from '" + path + "'";
      return false;
    }
    const auto [first, inserted] = path_of_clip.emplace(row.clip, path);
    if (!inserted) {
      *error = pattern + ": '" + first->second + "' and '" + path + "' both make clip id '" + row.clip +
               "'; write a manifest with a 'clip' column";
      return false;
    }
    manifest->rows.push_back(std::move(row));
  }
  return true;
}

std::vector<ManifestRow> ShardRows(const std::vector<ManifestRow>& rows, int shard, int num_shards) {
  std::vector<ManifestRow> selected;
  for (size_t i = static_cast<size_t>(shard); i < rows.size(); i += static_cast<size_t>(num_shards)) {
    selected.push_back(rows[i]);
  }
  return selected;
}

bool ParseShard(const std::string& text, int* shard, int* num_shards, std::string* error) {
  const size_t slash = text.find('/');
  auto parse = [](const std::string& digits, int* value) {
    if (digits.empty() || digits.size() > 6 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) return false;
    *value = std::stoi(digits);
    return true;
  };
  if (slash == std::string::npos || !parse(text.substr(0, slash), shard) || !parse(text.substr(slash + 1), num_shards) ||
      *num_shards < 1 || *shard >= *num_shards) {
    *error = "--shard must be I/N with 0 <= I < N (e.g. 3/64), got '" + text + "'";
    return false;
  }
  return true;
}

}  // namespace wavefit::tools::batch
