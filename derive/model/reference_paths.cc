#include "model/reference_paths.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <hofa/error.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>
#include <utility>

#include "model/mission.h"

namespace hofa {
namespace {

// The file's bytes, read as an MJCF file is (SECURITY.md): a regular file, not a link, within
// the size bound, opened without blocking and never as the controlling terminal.
std::string read_untrusted(const std::string& path, const SourceLocation& where, const CsvLimits& limits) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  const std::string shown = "the CSV file '" + path + "'";
  if (fd < 0) {
    throw Error(where, shown + (errno == ELOOP ? " is a symbolic link, which hofa does not follow"
                                               : " cannot be opened (" + std::string(std::strerror(errno)) + ")"));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat status {};
  if (::fstat(fd, &status) != 0 || !S_ISREG(status.st_mode)) throw Error(where, shown + " is not a regular file");
  if (static_cast<std::size_t>(status.st_size) > limits.bytes) {
    throw Error(where, shown + " is larger than " + std::to_string(limits.bytes >> 20) + " MiB");
  }
  std::string bytes(static_cast<std::size_t>(status.st_size), '\0');
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::pread(fd, &bytes[done], bytes.size() - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  bytes.resize(done);
  return bytes;
}

struct Cell {
  std::string text;
  int column;  // 1-based, of its first character
};

std::vector<Cell> cells_of(const std::string& line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = line.find(',', start);
    std::string text = line.substr(start, end == std::string::npos ? std::string::npos : end - start);
    std::size_t first = text.find_first_not_of(" \t"), last = text.find_last_not_of(" \t");
    const int column = static_cast<int>(start + (first == std::string::npos ? 0 : first)) + 1;
    cells.push_back({first == std::string::npos ? "" : text.substr(first, last - first + 1), column});
    if (end == std::string::npos) return cells;
    start = end + 1;
  }
}

}  // namespace

PiecewisePolynomial sampled_reference(const std::vector<double>& t, const std::vector<double>& values) {
  if (t.size() != values.size()) {
    throw Error({}, "t has " + std::to_string(t.size()) + " samples and the values " + std::to_string(values.size()) +
                        ": they must be as many");
  }
  if (t.size() < 4) throw Error({}, "a sampled reference needs 4 samples or more (it has " + std::to_string(t.size()) + ")");
  PathProblem problem;
  problem.minimized = 4, problem.continuity = 6, problem.degree = 7;
  for (std::size_t i = 0; i < t.size(); ++i) {
    for (const auto& [name, x] : {std::pair<const char*, double>{"t", t[i]}, {"values", values[i]}}) {
      if (std::isfinite(x)) continue;
      std::ostringstream message;
      message << name << "[" << i << "] = " << (std::isnan(x) ? "nan" : x < 0 ? "-inf" : "inf") << " is not a finite number";
      throw Error({}, message.str());
    }
    if (i > 0 && !(t[i] > t[i - 1])) {
      std::ostringstream message;
      message.precision(17);
      message << "t[" << i << "] = " << t[i] << " does not follow t[" << i - 1 << "] = " << t[i - 1]
              << ": the times must increase";
      throw Error({}, message.str());
    }
    problem.conditions.push_back({static_cast<int>(i), 0, values[i]});
    problem.knots.push_back(t[i]);
  }
  return minimum_derivative_path(problem);
}

PiecewisePolynomial read_csv_reference(const Spec& spec, const Spec::Control::Csv& csv, const CsvLimits& limits) {
  const std::string& name = csv.file.text;
  bool climbs = name.empty() || name[0] == '/';
  for (std::size_t at = 0; !climbs && at <= name.size();) {  // no component `..`
    const std::size_t end = std::min(name.find('/', at), name.size());
    climbs = name.compare(at, end - at, "..") == 0 && end - at == 2;
    at = end + 1;
  }
  if (climbs) throw Error(csv.file.where, "a CSV reference is a file in the spec's directory or below it, a relative path without '..'");
  const std::size_t slash = spec.path.find_last_of('/');
  const std::string path = (slash == std::string::npos ? "" : spec.path.substr(0, slash + 1)) + name;
  const std::string text = read_untrusted(path, csv.file.where, limits);
  if (text.find('\0') != std::string::npos) throw Error({path, 0, 0}, "a CSV file is text: this one holds a NUL byte");
  std::vector<std::string> lines;
  for (std::size_t at = 0; at < text.size();) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(at, end - at);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    at = end + 1;
  }
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string::npos) lines.pop_back();
  if (lines.empty()) throw Error({path, 0, 0}, "the CSV file is empty: it needs a header (t and the column) and rows");
  const std::vector<Cell> header = cells_of(lines[0]);
  int t_column = -1, value_column = -1;
  std::string names;
  for (std::size_t i = 0; i < header.size(); ++i) {
    names += (i ? ", " : "") + printable(header[i].text);
    if (header[i].text == "t") t_column = static_cast<int>(i);
    if (header[i].text == csv.column.text) value_column = static_cast<int>(i);
  }
  if (t_column < 0) throw Error({path, 1, 1}, "the CSV's header has no column t (it names " + names + ")");
  if (value_column < 0) throw Error(csv.column.where, "the CSV file '" + path + "' has no column '" + csv.column.text + "' (it names " + names + ")");
  if (lines.size() - 1 > limits.rows) throw Error({path, 0, 0}, "a CSV reference holds at most " + std::to_string(limits.rows) + " rows");
  std::vector<double> times, samples;
  for (std::size_t row = 1; row < lines.size(); ++row) {
    const int line = static_cast<int>(row) + 1;
    const std::vector<Cell> cells = cells_of(lines[row]);
    if (cells.size() != header.size()) {
      throw Error({path, line, 1}, "a row of " + std::to_string(cells.size()) + " cells where the header names " +
                                       std::to_string(header.size()));
    }
    double values[2];
    for (int k = 0; k < 2; ++k) {
      const Cell& cell = cells[static_cast<std::size_t>(k == 0 ? t_column : value_column)];
      char* end = nullptr;
      errno = 0;
      const double x = cell.text.empty() ? std::nan("") : std::strtod(cell.text.c_str(), &end);
      if (cell.text.empty() || *end != '\0' || !std::isfinite(x)) {
        throw Error({path, line, cell.column}, "'" + printable(cell.text) + "' is not a finite number");
      }
      values[k] = x;
    }
    if (!times.empty() && !(values[0] > times.back())) {
      std::ostringstream message;
      message.precision(17);
      message << "t = " << values[0] << " does not follow t = " << times.back() << ": the times must increase";
      throw Error({path, line, cells[static_cast<std::size_t>(t_column)].column}, message.str());
    }
    times.push_back(values[0]);
    samples.push_back(values[1]);
  }
  if (times.size() < 4) throw Error({path, 0, 0}, "a CSV reference needs 4 rows or more (it has " + std::to_string(times.size()) + ")");
  try {
    return sampled_reference(times, samples);
  } catch (const Error& e) {
    throw Error(csv.where, "the CSV reference's path: " + e.message());
  }
}

ReferencePaths reference_paths(const Spec& spec, const std::vector<std::string>& outputs, int jets, const Mission* mission) {
  ReferencePaths paths = mission != nullptr ? mission->paths : ReferencePaths(outputs.size());
  bool any = mission != nullptr;
  for (const Spec::Control& c : spec.control) {
    if (!c.csv) continue;
    const auto o = std::find(outputs.begin(), outputs.end(), c.output.text);
    if (o == outputs.end()) continue;  // the design reports it
    if (jets - 1 > 6) {
      throw Error(c.csv->where, "the law reads r up to its derivative " + std::to_string(jets - 1) +
                                    "; a CSV reference is continuous up to the 6th");
    }
    paths[static_cast<std::size_t>(o - outputs.begin())] = read_csv_reference(spec, *c.csv);
    any = true;
  }
  return any ? paths : ReferencePaths{};
}

}  // namespace hofa
