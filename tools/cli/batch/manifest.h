#pragma once

// The clip list of `wavefit batch`: a CSV manifest, or one made from a glob of marker files.

#include <string>
#include <vector>

namespace wavefit::tools::batch {

/// One clip of a batch: fitted by `wavefit fit --markers=markers [--flagfile=flagfile] flags...
/// --out=DIR/clip`.
struct ManifestRow {
  int index = 0;          ///< 0-based position in the manifest: the order of the summaries.
  int line = 0;           ///< 1-based line of the row in the manifest; 0 for a glob.
  std::string clip;       ///< Clip id: the name of its output folder, unique in the manifest.
  std::string markers;    ///< Marker file (.c3d/.trc), resolved against the manifest's folder.
  std::string flagfile;   ///< Flag file for this clip, resolved likewise; empty: none.
  std::vector<std::string> flags;  ///< Extra `wavefit fit` flags, e.g. "--end=3".
};

struct Manifest {
  std::string path;  ///< The manifest file, or the glob, as given; named in errors.
  std::vector<ManifestRow> rows;
};

/// Parses the text of a manifest, a CSV file with a header row naming its columns:
///
///   clip,markers,flagfile,flags
///   85_02,cmu/85/85_02.c3d,../configs/robots/g1.flags,--end=3 --method=bspline
///
/// - `markers` (required): the marker file, relative to `base_dir` (the manifest's folder)
///   unless absolute.
/// - `clip` (optional): the clip id, letters, digits, '.', '_' and '-' only, not starting with
///   '.'. Empty or without the column: the marker file's name without its extension, other
///   characters replaced by '_' (so "85_02.c3d" is clip "85_02").
/// - `flagfile` (optional): a `--flagfile` for this clip, relative to `base_dir` like `markers`.
/// - `flags` (optional): further `wavefit fit` flags separated by spaces, each starting with
///   "--"; their values are passed as they are (paths in them are relative to the working
///   directory, as on the command line).
///
/// As in wavefit's other CSV files: blank lines and lines starting with '#' are skipped, fields
/// are trimmed, CRLF line ends are accepted, and there is no quoting (a field holds no comma).
/// Unknown columns are an error, so a misspelt one is never ignored.
/// @returns false with a one-line error "PATH:LINE: MESSAGE" naming the row (or "PATH: ..." for
/// the header): no header, a missing `markers` column or value, an unknown or repeated column, a
/// row with more fields than the header, a bad clip id or flag, a duplicate clip id (naming the
/// line of the first), no rows. Pure: reads no file.
bool ParseManifest(const std::string& text,
                   const std::string& path,
                   const std::string& base_dir,
                   Manifest* manifest,
                   std::string* error);

/// Checks that every row's marker file and flag file exist and are regular files.
/// @returns false with "PATH:LINE: markers file 'FILE' does not exist" (or is not a file).
bool CheckManifestFiles(const Manifest& manifest, std::string* error);

/// Reads and parses a manifest file, then checks its files (ParseManifest, CheckManifestFiles);
/// paths are resolved against the manifest's folder.
bool ReadManifest(const std::string& path, Manifest* manifest, std::string* error);

/// True when `path` matches the glob `pattern`, component by component: '*' and '?' and
/// [...] within one path component (as fnmatch(3) with FNM_PATHNAME), '**' as a whole component
/// matches any number of folders, including none. Names starting with '.' match only a pattern
/// component starting with '.'. Pure.
bool MatchGlob(const std::string& pattern, const std::string& path);

/// The clip id MakeManifestFromGlob gives `path` (relative to the glob's fixed leading folders
/// `root`): the relative path without the file extension, '/' and characters not allowed in an
/// id replaced by '_' ("captures/85/85_02.c3d" under "captures" is "85_85_02"), so clips of
/// different folders with the same file name stay apart. Pure.
std::string ClipIdFromGlobPath(const std::string& root, const std::string& path);

/// A manifest of the files matching `pattern` (MatchGlob; relative to the working directory
/// unless absolute), sorted by path, each with `flagfile` (may be empty). @returns false with
/// "PATTERN: ..." when nothing matches, the fixed leading folders do not exist, or two files get
/// the same clip id.
bool MakeManifestFromGlob(const std::string& pattern,
                          const std::string& flagfile,
                          Manifest* manifest,
                          std::string* error);

/// Every `num_shards`-th row starting at `shard` (0-based): rows shard, shard + num_shards, ...
/// @pre 0 <= shard < num_shards.
std::vector<ManifestRow> ShardRows(const std::vector<ManifestRow>& rows, int shard, int num_shards);

/// Parses "I/N" with 0 <= I < N. @returns false with an error naming the value.
bool ParseShard(const std::string& text, int* shard, int* num_shards, std::string* error);

}  // namespace wavefit::tools::batch
