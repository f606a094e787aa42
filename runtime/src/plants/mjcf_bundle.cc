#include "mjcf_bundle.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <utility>
#include <vector>

#include "hofa/base/error.h"

namespace hofa {
namespace {

// A file name for a message: printable, in quotes.
std::string quoted(const std::string& name) { return "'" + printable(name) + "'"; }

bool same_name(const std::string& a, const char* b) {
  return a.size() == std::strlen(b) && std::equal(a.begin(), a.end(), b, [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

bool ends_with(const std::string& name, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return name.size() >= n && same_name(name.substr(name.size() - n), suffix);
}

// What a file that is not a regular one is, for the message.
const char* kind_of(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// One of the model's files, opened without blocking (a FIFO opens at once) and never as the
// controlling terminal; hofa::Error unless it is a regular file within the size bound.
class BundleFile {
 public:
  BundleFile(const std::string& model, const std::string& name, const char* what, const MjcfLimits& limits)
      : model_(model), name_(name), what_(what), fd_(::open(name.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC)) {
    if (fd_.fd < 0) fail(std::string("cannot be opened (") + std::strerror(errno) + ")");
    struct stat status {};
    if (::fstat(fd_.fd, &status) != 0) fail(std::string("cannot be read (") + std::strerror(errno) + ")");
    if (!S_ISREG(status.st_mode)) fail(std::string("is ") + kind_of(status.st_mode) + ", not a regular file");
    size_ = static_cast<std::size_t>(status.st_size);
    if (size_ > limits.file_megabytes << 20) {
      fail("is larger than " + std::to_string(limits.file_megabytes) + " MiB");
    }
  }

  // Its first `count` bytes at most (all of it by default).
  [[nodiscard]] std::string read(std::size_t count = SIZE_MAX) const {
    std::string text(std::min(count, size_), '\0');
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::pread(fd_.fd, &text[done], text.size() - done, static_cast<off_t>(done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;  // the file shrank: what it has
      done += static_cast<std::size_t>(n);
    }
    text.resize(done);
    return text;
  }
  [[noreturn]] void fail(const std::string& what) const {
    const std::string of = name_ == model_ ? "the MJCF model " + quoted(name_)
                                           : std::string("the ") + what_ + " " + quoted(name_) + " of the MJCF model " + quoted(model_);
    throw Error({model_, 0, 0}, of + " " + what);
  }

 private:
  struct Descriptor {
    int fd;
    explicit Descriptor(int f) : fd(f) {}
    ~Descriptor() {
      if (fd >= 0) ::close(fd);
    }
    Descriptor(const Descriptor&) = delete;
    Descriptor& operator=(const Descriptor&) = delete;
  };
  std::string model_, name_;
  const char* what_;
  Descriptor fd_;  // closed however the constructor ends
  std::size_t size_ = 0;
};

// An element of an XML text as hofa reads it before MuJoCo (tinyxml2) does: its name, its
// attributes (entities decoded) and its depth, the top element 1. Comments, declarations,
// CDATA and text are skipped. The reading is one pass without recursion, whatever the nesting.
struct Element {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  int depth = 0;
  [[nodiscard]] const std::string* attribute(const char* key) const {
    for (const auto& [k, v] : attributes) {
      if (same_name(k, key)) return &v;
    }
    return nullptr;
  }
};

// A character reference's code point in UTF-8.
void append_utf8(std::string& text, unsigned long code) {
  if (code < 0x80) {
    text += static_cast<char>(code);
    return;
  }
  const int continuation = code < 0x800 ? 1 : code < 0x10000 ? 2 : 3;
  text += static_cast<char>(((0xff00 >> (continuation + 1)) & 0xff) | (code >> (6 * continuation)));
  for (int k = continuation - 1; k >= 0; --k) text += static_cast<char>(0x80 | ((code >> (6 * k)) & 0x3f));
}

// An attribute's value with &lt; &gt; &amp; &quot; &apos; and &#N; &#xN; decoded, as tinyxml2
// decodes them; other entities kept as written.
std::string decoded(const std::string& value) {
  static const std::pair<const char*, char> named[] = {{"lt", '<'}, {"gt", '>'}, {"amp", '&'}, {"quot", '"'}, {"apos", '\''}};
  std::string text;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::size_t end = value[i] == '&' ? value.find(';', i) : std::string::npos;
    if (end == std::string::npos || end - i > 12) {
      text += value[i];
      continue;
    }
    const std::string entity = value.substr(i + 1, end - i - 1);
    const auto found = std::find_if(std::begin(named), std::end(named), [&](const auto& e) { return entity == e.first; });
    const bool hex = entity.size() > 1 && entity[1] == 'x';
    const unsigned long code = entity.size() > 1 && entity[0] == '#' ? std::strtoul(entity.c_str() + (hex ? 2 : 1), nullptr, hex ? 16 : 10) : 0;
    if (found != std::end(named)) {
      text += found->second;
    } else if (code > 0 && code <= 0x10ffff) {
      append_utf8(text, code);
    } else {
      text += value.substr(i, end - i + 1);
    }
    i = end;
  }
  return text;
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// Calls visit(element) for every start tag of `text`, in order.
template <class Visit>
void scan_elements(const std::string& text, Visit visit) {
  int depth = 0;
  std::size_t at = 0;
  const auto skip_past = [&](const char* end) {
    const std::size_t found = text.find(end, at);
    at = found == std::string::npos ? text.size() : found + std::strlen(end);
  };
  while ((at = text.find('<', at)) != std::string::npos) {
    if (text.compare(at, 4, "<!--") == 0) {
      skip_past("-->");
    } else if (text.compare(at, 9, "<![CDATA[") == 0) {
      skip_past("]]>");
    } else if (text.compare(at, 2, "<?") == 0) {
      skip_past("?>");
    } else if (text.compare(at, 2, "<!") == 0) {
      skip_past(">");
    } else if (text.compare(at, 2, "</") == 0) {
      depth = std::max(0, depth - 1);
      skip_past(">");
    } else {
      Element element;
      std::size_t i = at + 1;
      while (i < text.size() && !is_space(text[i]) && text[i] != '>' && text[i] != '/') element.name += text[i++];
      bool closed = false;
      while (i < text.size() && text[i] != '>') {
        if (text[i] == '/') {
          closed = true, ++i;
          continue;
        }
        if (is_space(text[i])) {
          ++i;
          continue;
        }
        closed = false;
        std::string key;
        while (i < text.size() && !is_space(text[i]) && text[i] != '=' && text[i] != '>' && text[i] != '/') key += text[i++];
        while (i < text.size() && is_space(text[i])) ++i;
        if (i >= text.size() || text[i] != '=') continue;
        ++i;
        while (i < text.size() && is_space(text[i])) ++i;
        if (i >= text.size() || (text[i] != '"' && text[i] != '\'')) continue;
        const std::size_t end = text.find(text[i], i + 1);
        if (end == std::string::npos) {
          i = text.size();
          break;
        }
        element.attributes.emplace_back(key, decoded(text.substr(i + 1, end - i - 1)));
        i = end + 1;
      }
      element.depth = ++depth;
      visit(element);
      if (closed) --depth;
      at = i;
    }
  }
}

// A number attribute (0 where it is not one).
double number(const Element& e, const char* key) {
  const std::string* value = e.attribute(key);
  const double x = value != nullptr ? std::strtod(value->c_str(), nullptr) : 0;
  return std::isfinite(x) && x > 0 ? x : 0;
}

// An asset file found in the model, to check once every <compiler> is read.
struct Asset {
  std::string file;
  const char* what;     // "mesh", "height field", "texture", "skin"
  bool texture_dir;     // under texturedir, else meshdir
  double copies = 1;    // a texture's faces (a cube's or a skybox's six)
};

// The include's or the asset's file as MuJoCo names it (user_util.cc mjuu_makefullname).
std::string full_name(const std::string& model_dir, const std::string& dir, const std::string& file) {
  if (!file.empty() && file[0] == '/') return file;
  if (!dir.empty() && dir[0] == '/') return dir + file;
  return model_dir + dir + file;
}

std::string with_slash(std::string dir) {
  if (!dir.empty() && dir.back() != '/' && dir.back() != '\\') dir += '/';
  return dir;
}

class BundleCheck {
 public:
  BundleCheck(const std::string& path, const MjcfLimits& limits)
      : model_(path), dir_(path.substr(0, path.find_last_of('/') + 1)), limits_(limits) {}

  std::vector<std::string> run() {
    struct Pending {
      std::string file;
      int depth_offset, include_depth;
    };
    std::vector<Pending> pending{{model_, 0, 0}};
    while (!pending.empty()) {
      const Pending next = pending.back();
      pending.pop_back();
      const BundleFile file(model_, next.file, "include", limits_);
      files_.push_back(next.file);
      bool top = true;
      scan_elements(file.read(), [&](const Element& e) {
        if (next.include_depth == 0 && top && !same_name(e.name, "mujoco")) {
          file.fail("is not MJCF: its top element is <" + printable(e.name) + ">, not <mujoco>");
        }
        top = false;
        const int depth = next.depth_offset + e.depth;
        if (depth > limits_.element_depth) {
          file.fail("nests elements more than " + std::to_string(limits_.element_depth) + " deep (<" +
                    printable(e.name) + ">, across the includes)");
        }
        if (const std::string* included = include(e)) {
          if (++includes_ > limits_.include_files) {
            file.fail("has more than " + std::to_string(limits_.include_files) + " includes");
          }
          if (next.include_depth + 1 > limits_.include_depth) {
            file.fail("includes " + quoted(*included) + " more than " + std::to_string(limits_.include_depth) +
                      " files deep (an include in an included file counts one deeper)");
          }
          // The included file's top element stands for the include; its children take its place.
          pending.push_back({dir_ + *included, depth - 2, next.include_depth + 1});
        }
        collect(file, e);
      });
    }
    for (const Asset& asset : assets_) check(asset);
    return files_;
  }

 private:
  static const std::string* include(const Element& e) {
    static const std::string none;
    if (!same_name(e.name, "include")) return nullptr;
    const std::string* file = e.attribute("file");
    return file != nullptr ? file : &none;
  }

  void collect(const BundleFile& file, const Element& e) {
    if (same_name(e.name, "compiler")) {
      for (const auto& [key, value] : e.attributes) {
        for (auto [name, dir] : {std::pair<const char*, std::string*>{"meshdir", &meshdir_}, {"texturedir", &texturedir_}}) {
          if (!same_name(key, name)) continue;
          if (dir->empty() || *dir == value) {
            *dir = value;
          } else {
            file.fail(std::string("gives the compiler's ") + name + " twice (" + quoted(*dir) + ", " + quoted(value) + ")");
          }
        }
      }
    } else if (same_name(e.name, "mesh") || same_name(e.name, "skin")) {
      if (const std::string* name = e.attribute("file")) assets_.push_back({*name, same_name(e.name, "mesh") ? "mesh" : "skin", false});
    } else if (same_name(e.name, "hfield")) {
      if (const std::string* name = e.attribute("file")) assets_.push_back({*name, "height field", false});
      cells(file, number(e, "nrow") * number(e, "ncol"), "a height field of", "rows x columns");
    } else if (same_name(e.name, "texture")) {
      const std::string* type = e.attribute("type");
      const double faces = type != nullptr && (same_name(*type, "cube") || same_name(*type, "skybox")) ? 6 : 1;
      bool files = false;
      for (const char* key : {"file", "fileright", "fileleft", "fileup", "filedown", "filefront", "fileback"}) {
        if (const std::string* name = e.attribute(key)) assets_.push_back({*name, "texture", true, faces}), files = true;
      }
      if (!files) cells(file, number(e, "width") * number(e, "height") * faces, "a texture of", "pixels");
    }
  }

  // hofa::Error where a height field or a texture has more than the limit's cells.
  void cells(const BundleFile& file, double count, const char* what, const char* unit) const {
    if (count > limits_.cells) {
      std::ostringstream text;
      text << "has " << what << " " << count << " " << unit << ", more than " << limits_.cells;
      file.fail(text.str());
    }
  }

  void check(const Asset& asset) const {
    const std::string name = full_name(dir_, with_slash(asset.texture_dir ? texturedir_ : meshdir_), asset.file);
    const BundleFile file(model_, name, asset.what, limits_);
    files_.push_back(name);
    if (std::string(asset.what) == "mesh" && ends_with(name, ".obj")) check_obj(file, file.read());
    if (std::string(asset.what) == "height field" || std::string(asset.what) == "texture") {
      const double size = image_size(file.read(24));
      const bool texture = std::string(asset.what) == "texture";
      cells(file, size * asset.copies, texture ? "a texture of" : "a height field of", texture ? "pixels" : "rows x columns");
    }
  }

  // Width x height of a PNG's header, or of MuJoCo's own format (two ints, then the data).
  static double image_size(const std::string& head) {
    const auto byte = [&](std::size_t i) { return static_cast<double>(static_cast<unsigned char>(head[i])); };
    if (head.size() >= 24 && head.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) {
      const auto big_endian = [&](std::size_t i) { return ((byte(i) * 256 + byte(i + 1)) * 256 + byte(i + 2)) * 256 + byte(i + 3); };
      return big_endian(16) * big_endian(20);
    }
    if (head.size() < 8) return 0;
    std::int32_t rows = 0, columns = 0;
    std::memcpy(&rows, head.data(), 4);
    std::memcpy(&columns, head.data() + 4, 4);
    return rows > 0 && columns > 0 ? static_cast<double>(rows) * columns : 0;
  }

  // The OBJ's faces as tinyobjloader reads them for MuJoCo's LoadOBJ (user_mesh.cc), which
  // copies vertex 3i..3i+2 for index i unchecked, and a normal and a texture coordinate for every
  // corner once the file has any: each index must name one the file has (1-based, or negative
  // counting back from the last one so far), and a face has three corners or more.
  static void check_obj(const BundleFile& file, const std::string& text) {
    struct Corner {
      long vertex, texcoord, normal;  // resolved, 0-based; -1 absent
      int line;
    };
    std::vector<Corner> corners;
    long vertices = 0, texcoords = 0, normals = 0;
    int line = 0;
    for (std::size_t at = 0; at < text.size();) {
      std::size_t end = text.find('\n', at);
      if (end == std::string::npos) end = text.size();
      ++line;
      std::size_t i = at;
      while (i < end && (text[i] == ' ' || text[i] == '\t')) ++i;
      const auto blank = [&](std::size_t k) { return k < end && (text[k] == ' ' || text[k] == '\t'); };
      if (text[i] == 'v' && blank(i + 1)) {
        ++vertices;
      } else if (text.compare(i, 2, "vt") == 0 && blank(i + 2)) {
        ++texcoords;
      } else if (text.compare(i, 2, "vn") == 0 && blank(i + 2)) {
        ++normals;
      } else if (text[i] == 'f' && blank(i + 1)) {
        int count = 0;
        for (i += 2; i < end;) {
          while (i < end && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r')) ++i;
          if (i >= end) break;
          Corner c{-1, -1, -1, line};
          long* parts[3] = {&c.vertex, &c.texcoord, &c.normal};
          const long so_far[3] = {vertices, texcoords, normals};
          for (int part = 0; part < 3 && i < end && text[i] != ' ' && text[i] != '\t' && text[i] != '\r'; ++part) {
            if (text[i] != '/') {
              const long index = std::strtol(text.c_str() + i, nullptr, 10);
              *parts[part] = index > 0 ? index - 1 : index < 0 ? so_far[part] + index : LONG_MIN;
              while (i < end && text[i] != '/' && text[i] != ' ' && text[i] != '\t' && text[i] != '\r') ++i;
            }
            if (i < end && text[i] == '/') ++i;
          }
          corners.push_back(c);
          ++count;
        }
        if (count < 3) file.fail("has a face of " + std::to_string(count) + " corners on line " + std::to_string(line));
      }
      at = end + 1;
    }
    for (const Corner& c : corners) {
      const auto bad = [&](long index, long count, bool required) { return (required || index != -1) && !(index >= 0 && index < count); };
      const char* what = bad(c.vertex, vertices, true)          ? "a vertex"
                         : bad(c.texcoord, texcoords, texcoords > 0) ? "a texture coordinate"
                         : bad(c.normal, normals, normals > 0)       ? "a normal"
                                                                     : nullptr;
      if (what != nullptr) {
        file.fail("has a face on line " + std::to_string(c.line) + " that names " + what + " it does not have (it has " +
                  std::to_string(vertices) + " vertices, " + std::to_string(texcoords) + " texture coordinates, " +
                  std::to_string(normals) + " normals; once it has any, every corner names one)");
      }
    }
  }

  std::string model_, dir_;
  const MjcfLimits& limits_;
  mutable std::vector<std::string> files_;  // read so far
  int includes_ = 0;
  std::string meshdir_, texturedir_;
  std::vector<Asset> assets_;
};

}  // namespace

std::vector<std::string> check_mjcf_bundle(const std::string& path, const MjcfLimits& limits) {
  return BundleCheck(path, limits).run();
}

}  // namespace hofa
