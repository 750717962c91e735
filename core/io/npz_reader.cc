#include "core/io/npz_reader.h"

#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace wavefit::io {
namespace {

constexpr std::uint32_t kLocalHeader = 0x04034b50, kCentralHeader = 0x02014b50,
                        kEndRecord = 0x06054b50;
constexpr std::uint32_t kZip64Locator = 0x07064b50, kZip64EndRecord = 0x06064b50;
// Far more than any motion file; keeps a corrupt size field from asking for an absurd buffer
// (and within the 32-bit counts of a single zlib call).
constexpr std::uint64_t kMaxMemberBytes = std::uint64_t{1} << 31;

// Bounds-checked little-endian reads from a byte string.
struct Bytes {
  const std::string& s;
  bool Has(std::uint64_t at, std::uint64_t n) const { return at <= s.size() && n <= s.size() - at; }
  std::uint64_t Get(std::uint64_t at, int n) const {
    std::uint64_t value = 0;
    for (int i = n - 1; i >= 0; --i) value = (value << 8) | static_cast<unsigned char>(s[at + i]);
    return value;
  }
};

// Sets a one-line error and returns false, for the many early exits of a parser.
bool Bad(std::string* error, const std::string& message) {
  *error = message;
  return false;
}

struct Member {
  std::string name;
  std::uint32_t crc = 0;
  int method = 0;
  std::uint64_t compressed = 0, uncompressed = 0, local_offset = 0;
};

// The element type of a dtype string such as "<f8", "|b1", "<U12".
struct Dtype {
  char order = '<';
  char kind = 0;
  std::int64_t count = 0;     // the number after the kind letter
  std::int64_t itemsize = 0;  // bytes per element
};

bool ParseDtype(const std::string& descr, Dtype* dtype) {
  size_t at = 0;
  if (!descr.empty() &&
      (descr[0] == '<' || descr[0] == '>' || descr[0] == '|' || descr[0] == '=')) {
    dtype->order = descr[0] == '>' ? '>' : '<';
    at = 1;
  }
  if (at >= descr.size()) return false;
  dtype->kind = descr[at++];
  if (at >= descr.size() || descr.size() - at > 9) return false;
  dtype->count = 0;
  for (; at < descr.size(); ++at) {
    if (descr[at] < '0' || descr[at] > '9') return false;
    dtype->count = dtype->count * 10 + (descr[at] - '0');
  }
  const std::int64_t n = dtype->count;
  dtype->itemsize = dtype->kind == 'U' ? 4 * n : n;
  switch (dtype->kind) {
    case 'f':
      return n == 4 || n == 8;
    case 'i':
    case 'u':
      return n == 1 || n == 2 || n == 4 || n == 8;
    case 'b':
      return n == 1;
    case 'U':
    case 'S':
      return true;
    default:
      return false;
  }
}

// The value after 'key': in a .npy header dict, or npos.
size_t FindValue(const std::string& dict, const std::string& key) {
  for (const char quote : {'\'', '"'}) {
    const size_t at = dict.find(quote + key + quote);
    if (at == std::string::npos) continue;
    size_t colon = dict.find(':', at + key.size() + 2);
    if (colon == std::string::npos) return colon;
    ++colon;
    while (colon < dict.size() && dict[colon] == ' ') ++colon;
    return colon;
  }
  return std::string::npos;
}

bool ParseHeaderDict(const std::string& dict, NpyArray* array, bool* fortran, std::string* what) {
  size_t at = FindValue(dict, "descr");
  if (at == std::string::npos || at >= dict.size() || (dict[at] != '\'' && dict[at] != '"')) {
    *what = "header has no plain 'descr' (structured dtypes are not supported)";
    return false;
  }
  const size_t end = dict.find(dict[at], at + 1);
  if (end == std::string::npos) return Bad(what, "header's 'descr' is not closed");
  array->descr = dict.substr(at + 1, end - at - 1);
  at = FindValue(dict, "fortran_order");
  if (at == std::string::npos) return Bad(what, "header has no 'fortran_order'");
  if (dict.compare(at, 4, "True") == 0)
    *fortran = true;
  else if (dict.compare(at, 5, "False") == 0)
    *fortran = false;
  else
    return Bad(what, "header's 'fortran_order' is neither True nor False");
  at = FindValue(dict, "shape");
  if (at == std::string::npos || at >= dict.size() || dict[at] != '(')
    return Bad(what, "header has no 'shape' tuple");
  array->shape.clear();
  for (++at; at < dict.size() && dict[at] != ')';) {
    if (dict[at] == ' ' || dict[at] == ',') {
      ++at;
      continue;
    }
    if (dict[at] < '0' || dict[at] > '9') return Bad(what, "header's 'shape' holds a non-integer");
    std::int64_t extent = 0;
    for (; at < dict.size() && dict[at] >= '0' && dict[at] <= '9'; ++at) {
      if (extent > (std::numeric_limits<std::int64_t>::max() - 9) / 10)
        return Bad(what, "shape too large");
      extent = extent * 10 + (dict[at] - '0');
    }
    array->shape.push_back(extent);
  }
  if (at >= dict.size()) return Bad(what, "header's 'shape' is not closed");
  return true;
}

// C-order bytes of a Fortran-order array: walks the C-order multi-index, adding the Fortran
// stride of each axis.
std::string FortranToC(const std::string& data,
                       const std::vector<std::int64_t>& shape,
                       std::int64_t itemsize) {
  const size_t n = shape.size();
  std::vector<std::int64_t> index(n, 0), stride(n, 1);
  for (size_t k = 1; k < n; ++k) stride[k] = stride[k - 1] * shape[k - 1];
  std::string out(data.size(), '\0');
  const std::int64_t count = itemsize > 0 ? static_cast<std::int64_t>(data.size()) / itemsize : 0;
  for (std::int64_t c = 0; c < count; ++c) {
    std::int64_t f = 0;
    for (size_t k = 0; k < n; ++k) f += index[k] * stride[k];
    std::memcpy(&out[c * itemsize], &data[f * itemsize], itemsize);
    for (size_t k = n; k-- > 0;) {
      if (++index[k] < shape[k]) break;
      index[k] = 0;
    }
  }
  return out;
}

bool Inflate(const std::string& in, std::uint64_t at, const Member& m, std::string* out) {
  out->assign(m.uncompressed, '\0');
  z_stream stream;
  std::memset(&stream, 0, sizeof(stream));
  if (inflateInit2(&stream, -MAX_WBITS) != Z_OK) return false;  // raw deflate, as zip stores it
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data() + at));
  stream.avail_in = static_cast<uInt>(m.compressed);
  // One spare byte, so that data longer than the declared size is noticed.
  std::string buffer(m.uncompressed + 1, '\0');
  stream.next_out = reinterpret_cast<Bytef*>(&buffer[0]);
  stream.avail_out = static_cast<uInt>(buffer.size());
  const int status = inflate(&stream, Z_FINISH);
  const bool ok = status == Z_STREAM_END && stream.total_out == m.uncompressed;
  inflateEnd(&stream);
  if (ok) out->assign(buffer, 0, m.uncompressed);
  return ok;
}

// Zip64 sizes and offset from a central record's extra field, for the fields set to 0xffffffff.
bool ReadZip64Extra(const Bytes& b, std::uint64_t at, std::uint64_t length, Member* m) {
  const std::uint64_t end = at + length;
  while (at + 4 <= end) {
    const std::uint64_t id = b.Get(at, 2), size = b.Get(at + 2, 2);
    at += 4;
    if (at + size > end) return false;
    if (id == 0x0001) {
      std::uint64_t p = at;
      for (std::uint64_t* field : {&m->uncompressed, &m->compressed, &m->local_offset}) {
        if (*field != 0xffffffffu) continue;
        if (p + 8 > at + size) return false;
        *field = b.Get(p, 8);
        p += 8;
      }
      return true;
    }
    at += size;
  }
  return m->uncompressed != 0xffffffffu && m->compressed != 0xffffffffu &&
         m->local_offset != 0xffffffffu;
}

// The central directory's offset and entry count, from the end record (or its Zip64 version).
bool FindCentralDirectory(const Bytes& b,
                          std::uint64_t* offset,
                          std::uint64_t* entries,
                          std::string* what) {
  const std::uint64_t size = b.s.size();
  if (size < 22) return Bad(what, "too short for a zip file (truncated?)");
  std::uint64_t end = size - 22;
  const std::uint64_t lowest = size > 22 + 0xffff ? size - 22 - 0xffff : 0;
  while (b.Get(end, 4) != kEndRecord) {
    if (end == lowest) return Bad(what, "no zip end record: truncated, or not an .npz file");
    --end;
  }
  *entries = b.Get(end + 10, 2);
  const std::uint64_t cd_size = b.Get(end + 12, 4);
  *offset = b.Get(end + 16, 4);
  if (*entries == 0xffff || cd_size == 0xffffffffu || *offset == 0xffffffffu) {
    if (end < 20 || b.Get(end - 20, 4) != kZip64Locator)
      return Bad(what, "Zip64 end record locator missing");
    const std::uint64_t at = b.Get(end - 12, 8);
    if (!b.Has(at, 56) || b.Get(at, 4) != kZip64EndRecord)
      return Bad(what, "Zip64 end record missing or truncated");
    *entries = b.Get(at + 32, 8);
    *offset = b.Get(at + 48, 8);
  }
  if (!b.Has(*offset, 0))
    return Bad(what, "central directory lies past the end of the file (truncated?)");
  return true;
}

bool ReadCentralDirectory(const Bytes& b, std::vector<Member>* members, std::string* what) {
  std::uint64_t at = 0, entries = 0;
  if (!FindCentralDirectory(b, &at, &entries, what)) return false;
  for (std::uint64_t i = 0; i < entries; ++i) {
    if (!b.Has(at, 46) || b.Get(at, 4) != kCentralHeader)
      return Bad(what, "corrupt central directory");
    Member m;
    if (b.Get(at + 8, 2) & 1) return Bad(what, "encrypted members are not supported");
    m.method = static_cast<int>(b.Get(at + 10, 2));
    m.crc = static_cast<std::uint32_t>(b.Get(at + 16, 4));
    m.compressed = b.Get(at + 20, 4);
    m.uncompressed = b.Get(at + 24, 4);
    const std::uint64_t name_length = b.Get(at + 28, 2), extra = b.Get(at + 30, 2),
                        comment = b.Get(at + 32, 2);
    m.local_offset = b.Get(at + 42, 4);
    if (!b.Has(at + 46, name_length + extra + comment))
      return Bad(what, "corrupt central directory");
    m.name = b.s.substr(at + 46, name_length);
    if (!ReadZip64Extra(b, at + 46 + name_length, extra, &m)) {
      return Bad(what, "member '" + m.name + "': corrupt Zip64 extra field");
    }
    members->push_back(m);
    at += 46 + name_length + extra + comment;
  }
  return true;
}

// A member's uncompressed bytes, checked against its size and CRC-32.
bool ExtractMember(const Bytes& b, const Member& m, std::string* data, std::string* what) {
  const std::string prefix = "member '" + m.name + "': ";
  if (!b.Has(m.local_offset, 30) || b.Get(m.local_offset, 4) != kLocalHeader) {
    return Bad(what, prefix + "local header missing (truncated or corrupt)");
  }
  const std::uint64_t start =
      m.local_offset + 30 + b.Get(m.local_offset + 26, 2) + b.Get(m.local_offset + 28, 2);
  if (!b.Has(start, m.compressed))
    return Bad(what, prefix + "data runs past the end of the file (truncated)");
  if (m.uncompressed > kMaxMemberBytes || m.compressed > kMaxMemberBytes)
    return Bad(what, prefix + "too large");
  if (m.method == 0) {
    if (m.compressed != m.uncompressed) return Bad(what, prefix + "stored sizes disagree");
    data->assign(b.s, start, m.compressed);
  } else if (m.method == 8) {
    if (!Inflate(b.s, start, m, data)) return Bad(what, prefix + "corrupt deflate data");
  } else {
    return Bad(
        what,
        prefix + "compression method " + std::to_string(m.method) + " (only stored and deflate)");
  }
  const std::uint32_t crc = static_cast<std::uint32_t>(
      crc32_z(crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(data->data()), data->size()));
  if (crc != m.crc) return Bad(what, prefix + "CRC-32 mismatch (corrupt data)");
  return true;
}

void AppendUtf8(std::uint32_t c, std::string* out) {
  if (c < 0x80) {
    out->push_back(static_cast<char>(c));
  } else if (c < 0x800) {
    out->push_back(static_cast<char>(0xc0 | (c >> 6)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3f)));
  } else if (c < 0x10000) {
    out->push_back(static_cast<char>(0xe0 | (c >> 12)));
    out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3f)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3f)));
  } else {
    out->push_back(static_cast<char>(0xf0 | (c >> 18)));
    out->push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3f)));
    out->push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3f)));
    out->push_back(static_cast<char>(0x80 | (c & 0x3f)));
  }
}

// Element `i` of size `n` bytes as an unsigned integer, in the array's byte order.
std::uint64_t Element(const std::string& data, std::int64_t at, int n, char order) {
  std::uint64_t value = 0;
  for (int k = 0; k < n; ++k) {
    const int byte = order == '>' ? k : n - 1 - k;
    value = (value << 8) | static_cast<unsigned char>(data[at + byte]);
  }
  return value;
}

}  // namespace

std::int64_t NpyNumElements(const NpyArray& array) {
  std::int64_t n = 1;
  for (std::int64_t extent : array.shape) n *= extent;
  return n;
}

bool ParseNpy(const std::string& bytes,
              const std::string& source,
              NpyArray* array,
              std::string* error) {
  const Bytes b{bytes};
  if (!b.Has(0, 10) || bytes.compare(0, 6, "\x93NUMPY") != 0)
    return Bad(error, source + ": not a .npy array");
  const int major = static_cast<unsigned char>(bytes[6]);
  if (major < 1 || major > 3)
    return Bad(error, source + ": unsupported .npy version " + std::to_string(major));
  const std::uint64_t length_bytes = major == 1 ? 2 : 4;
  if (!b.Has(8, length_bytes)) return Bad(error, source + ": truncated .npy header");
  const std::uint64_t header_length = b.Get(8, static_cast<int>(length_bytes)),
                      start = 8 + length_bytes;
  if (!b.Has(start, header_length)) return Bad(error, source + ": truncated .npy header");
  bool fortran = false;
  std::string what;
  if (!ParseHeaderDict(bytes.substr(start, header_length), array, &fortran, &what)) {
    return Bad(error, source + ": " + what);
  }
  Dtype dtype;
  if (!ParseDtype(array->descr, &dtype))
    return Bad(error, source + ": unsupported dtype '" + array->descr + "'");
  std::uint64_t expected = static_cast<std::uint64_t>(dtype.itemsize);
  for (std::int64_t extent : array->shape) {
    if (extent != 0 &&
        expected > std::numeric_limits<std::uint64_t>::max() / static_cast<std::uint64_t>(extent)) {
      return Bad(error, source + ": shape too large");
    }
    expected *= static_cast<std::uint64_t>(extent);
  }
  const std::uint64_t have = bytes.size() - start - header_length;
  if (have != expected) {
    return Bad(error,
               source + ": " + std::to_string(have) + " data bytes for a shape needing " +
                   std::to_string(expected) + " (truncated or corrupt)");
  }
  array->data = bytes.substr(start + header_length);
  if (fortran && array->shape.size() > 1)
    array->data = FortranToC(array->data, array->shape, dtype.itemsize);
  return true;
}

bool ParseNpz(const std::string& bytes,
              const std::string& source,
              std::vector<NpyArray>* arrays,
              std::string* error) {
  arrays->clear();
  const Bytes b{bytes};
  std::vector<Member> members;
  std::string what;
  if (!ReadCentralDirectory(b, &members, &what)) return Bad(error, source + ": " + what);
  std::set<std::string> names;
  for (const Member& m : members) {
    const std::string kSuffix = ".npy";
    if (m.name.size() < kSuffix.size() ||
        m.name.compare(m.name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0) {
      continue;
    }
    std::string data;
    if (!ExtractMember(b, m, &data, &what)) return Bad(error, source + ": " + what);
    NpyArray array;
    if (!ParseNpy(data, source + ": " + m.name, &array, error)) return false;
    array.name = m.name.substr(0, m.name.size() - kSuffix.size());
    if (!names.insert(array.name).second)
      return Bad(error, source + ": two members named '" + m.name + "'");
    arrays->push_back(std::move(array));
  }
  return true;
}

bool ReadNpz(const std::string& path, std::vector<NpyArray>* arrays, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Bad(error, path + ": cannot open file");
  std::ostringstream contents;
  contents << in.rdbuf();
  if (in.bad()) return Bad(error, path + ": read error");
  return ParseNpz(contents.str(), path, arrays, error);
}

const NpyArray* FindNpyArray(const std::vector<NpyArray>& arrays, const std::string& name) {
  for (const NpyArray& array : arrays) {
    if (array.name == name) return &array;
  }
  return nullptr;
}

bool NpyToDoubles(const NpyArray& array, std::vector<double>* values, std::string* error) {
  Dtype dtype;
  if (!ParseDtype(array.descr, &dtype) || dtype.kind == 'U' || dtype.kind == 'S') {
    return Bad(error, array.name + ": dtype '" + array.descr + "' is not numeric");
  }
  const std::int64_t n = NpyNumElements(array);
  const int size = static_cast<int>(dtype.itemsize);
  values->resize(n);
  for (std::int64_t i = 0; i < n; ++i) {
    const std::uint64_t bits = Element(array.data, i * size, size, dtype.order);
    double& v = (*values)[i];
    if (dtype.kind == 'f' && size == 4) {
      float f;
      const std::uint32_t b32 = static_cast<std::uint32_t>(bits);
      std::memcpy(&f, &b32, 4);
      v = f;
    } else if (dtype.kind == 'f') {
      std::memcpy(&v, &bits, 8);
    } else if (dtype.kind == 'i') {
      // Sign-extend from the element's width.
      const int shift = 64 - 8 * size;
      v = static_cast<double>(static_cast<std::int64_t>(bits << shift) >> shift);
    } else {
      v = static_cast<double>(bits);
    }
  }
  return true;
}

bool NpyToStrings(const NpyArray& array, std::vector<std::string>* values, std::string* error) {
  Dtype dtype;
  if (!ParseDtype(array.descr, &dtype) || (dtype.kind != 'U' && dtype.kind != 'S')) {
    return Bad(error, array.name + ": dtype '" + array.descr + "' is not a string type");
  }
  const std::int64_t n = NpyNumElements(array);
  values->assign(n, std::string());
  for (std::int64_t i = 0; i < n; ++i) {
    std::string& text = (*values)[i];
    if (dtype.kind == 'S') {
      text = array.data.substr(i * dtype.itemsize, dtype.itemsize);
      text.erase(text.find_last_not_of('\0') + 1);
      continue;
    }
    std::int64_t length = dtype.count;
    while (length > 0 &&
           Element(array.data, (i * dtype.count + length - 1) * 4, 4, dtype.order) == 0)
      --length;
    for (std::int64_t k = 0; k < length; ++k) {
      const std::uint64_t c = Element(array.data, (i * dtype.count + k) * 4, 4, dtype.order);
      if (c > 0x10ffff || (c >= 0xd800 && c < 0xe000)) {
        return Bad(error,
                   array.name + ": element " + std::to_string(i) + " holds an invalid code point");
      }
      AppendUtf8(static_cast<std::uint32_t>(c), &text);
    }
  }
  return true;
}

}  // namespace wavefit::io
