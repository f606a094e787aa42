#include "cli/sweep_shards.h"

#include <hofa/error.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace hofa {
namespace {

constexpr double kLargest = std::numeric_limits<double>::max();
constexpr const char* kNotAShard = "not the records of a hofa sweep shard (hofa sweep --shard K/N --json F)";
constexpr long kMaxTrials = 1'000'000'000;  // hofa sweep's --trials
constexpr std::size_t kMaxNumberLength = 32;  // hofa writes at most 24 characters (%.17g)

// A shard's text in a message, on one line.
std::string quoted_text(const std::string& text) { return "'" + printable(text) + "'"; }

// A shard's text read as JSON (RFC 8259) in the shape hofa writes it: each reader takes one value
// of the kind its field has, so the reading nests no deeper than the format (a record's outcome's
// list) whatever the text, and nothing but JSON is read (no YAML anchors, aliases or tags).
class ShardText {
 public:
  ShardText(const std::string& name, const std::string& text) : name_(name), text_(text) {}

  [[noreturn]] void fail(const std::string& message) const { fail_at(at_, message); }

  [[noreturn]] void fail_at(std::size_t at, const std::string& message) const {
    int line = 1, column = 1;
    for (std::size_t i = 0; i < at && i < text_.size(); ++i) column = text_[i] == '\n' ? (++line, 1) : column + 1;
    throw Error({name_, line, column}, message);
  }

  // Where the next value starts.
  std::size_t position() {
    while (at_ < text_.size() && (text_[at_] == ' ' || text_[at_] == '\t' || text_[at_] == '\n' || text_[at_] == '\r')) {
      ++at_;
    }
    return at_;
  }
  bool ends() { return position() == text_.size(); }

  // Whether `word` comes next (then it is taken).
  bool take(const std::string& word) {
    if (text_.compare(position(), word.size(), word) != 0) return false;
    at_ += word.size();
    return true;
  }
  void expect(const std::string& word, const std::string& what) {
    if (!take(word)) fail("expected " + what);
  }

  // {"name": value, ...}: member(name, where) reads each value; a name given twice is refused.
  // Returns the names given.
  template <typename Member>
  std::set<std::string> object(const Member& member) {
    expect("{", "'{'");
    std::set<std::string> names;
    if (take("}")) return names;
    do {
      const std::size_t where = position();
      const std::string name = string();
      if (!names.insert(name).second) fail_at(where, "the field " + quoted_text(name) + " is given twice");
      expect(":", "':' after a field's name");
      member(name, where);
    } while (take(","));
    expect("}", "',' or '}'");
    return names;
  }

  // [value, ...]: element() reads each.
  template <typename Element>
  void array(const Element& element) {
    expect("[", "'['");
    if (take("]")) return;
    do element();
    while (take(","));
    expect("]", "',' or ']'");
  }

  // A string of ASCII (all a shard's strings are; its escapes \" \\ \/ \b \f \n \r \t and \u00XX).
  std::string string() {
    expect("\"", "a string");
    std::string s;
    for (;;) {
      if (at_ >= text_.size()) fail("a string that does not end");
      const char c = text_[at_++];
      if (c == '"') return s;
      if (static_cast<unsigned char>(c) < 0x20) fail_at(at_ - 1, "a control character in a string (JSON escapes it)");
      if (c != '\\') {
        s += c;
        continue;
      }
      const char escaped = at_ < text_.size() ? text_[at_++] : '\0';
      static const std::map<char, char> kEscapes = {{'"', '"'},  {'\\', '\\'}, {'/', '/'},  {'b', '\b'},
                                                    {'f', '\f'}, {'n', '\n'},  {'r', '\r'}, {'t', '\t'}};
      const auto known = kEscapes.find(escaped);
      if (known != kEscapes.end()) {
        s += known->second;
      } else if (escaped == 'u') {
        s += ascii_escape();
      } else {
        fail_at(at_ - 2, "an unknown escape in a string");
      }
    }
  }

  // A JSON number, finite; null (NaN) where `null_allowed`.
  double number(bool null_allowed) {
    const std::size_t where = position();
    if (null_allowed && take("null")) return std::nan("");
    const std::size_t end = number_end(false);
    const double value = std::strtod(text_.substr(where, end - where).c_str(), nullptr);
    if (!std::isfinite(value)) fail_at(where, "a number beyond the range of a double");
    at_ = end;
    return value;
  }

  // A JSON integer from `lowest` to `highest`.
  long whole(long lowest, long highest, const std::string& what) {
    const std::size_t where = position();
    const std::size_t end = number_end(true);
    errno = 0;
    const long long value = std::strtoll(text_.substr(where, end - where).c_str(), nullptr, 10);
    if (errno != 0 || value < lowest || value > highest) {
      fail_at(where, what + " must be a whole number from " + std::to_string(lowest) + " to " + std::to_string(highest));
    }
    at_ = end;
    return static_cast<long>(value);
  }

  bool boolean() {
    if (take("true")) return true;
    if (take("false")) return false;
    fail("expected true or false");
  }

  std::vector<double> numbers(bool null_allowed) {
    std::vector<double> values;
    array([&] { values.push_back(number(null_allowed)); });
    return values;
  }

  // The same, each from `lowest` to `highest` (null aside): what hofa writes there can be no
  // other (an RMS is not negative, a fraction not above 1).
  std::vector<double> numbers(bool null_allowed, double lowest, double highest, const char* what) {
    std::vector<double> values;
    array([&] {
      const std::size_t where = position();
      const double value = number(null_allowed);
      if (!std::isnan(value) && !(lowest <= value && value <= highest)) {
        std::ostringstream text;
        text << what << " must be from " << lowest << " to " << highest << ", got " << value;
        fail_at(where, text.str());
      }
      values.push_back(value);
    });
    return values;
  }

  std::vector<std::string> strings() {
    std::vector<std::string> values;
    array([&] { values.push_back(string()); });
    return values;
  }

 private:
  // \uXXXX of a character below U+0080 (a shard's strings are ASCII).
  char ascii_escape() {
    unsigned code = 0;
    for (int k = 0; k < 4; ++k, ++at_) {
      const char h = at_ < text_.size() ? text_[at_] : '\0';
      if (!std::isxdigit(static_cast<unsigned char>(h))) fail("a \\u escape needs four hexadecimal digits");
      code = code * 16 + static_cast<unsigned>(std::isdigit(static_cast<unsigned char>(h)) ? h - '0' : std::tolower(h) - 'a' + 10);
    }
    if (code >= 0x80) fail_at(at_ - 6, "a \\u escape beyond ASCII (a shard's strings are ASCII)");
    return static_cast<char>(code);
  }

  // The end of the number (`integer`: without fraction or exponent) that starts here.
  std::size_t number_end(bool integer) const {
    std::size_t i = at_;
    const auto digits = [&] {
      const std::size_t from = i;
      while (i < text_.size() && std::isdigit(static_cast<unsigned char>(text_[i]))) ++i;
      return i > from;
    };
    const auto next = [&](const char* any) { return i < text_.size() && std::strchr(any, text_[i]) != nullptr; };
    if (next("-")) ++i;
    if (next("0")) {
      ++i;
    } else if (!digits()) {
      fail(integer ? "expected a whole number" : "expected a number");
    }
    if (!integer && next(".")) {
      ++i;
      if (!digits()) fail_at(i, "expected a digit after '.'");
    }
    if (!integer && next("eE")) {
      ++i;
      if (next("+-")) ++i;
      if (!digits()) fail_at(i, "expected the digits of an exponent");
    }
    if (i - at_ > kMaxNumberLength) fail("a number longer than " + std::to_string(kMaxNumberLength) + " characters");
    return i;
  }

  const std::string& name_;
  const std::string& text_;
  std::size_t at_ = 0;
};

// A name as a spec gives it (derive/spec/spec.cc): letters, digits and '_', not a digit first.
bool is_identifier(const std::string& s) {
  bool valid = !s.empty() && (std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_');
  for (char c : s) valid = valid && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  return valid;
}

// One line of printable ASCII.
bool is_printable_line(const std::string& s) {
  for (char c : s) {
    if (c < 0x20 || c > 0x7e) return false;
  }
  return true;
}

std::string identifier(ShardText& in, const std::string& what) {
  const std::size_t where = in.position();
  std::string name = in.string();
  if (!is_identifier(name)) in.fail_at(where, what + " " + quoted_text(name) + " is not an identifier (letters, digits, '_')");
  return name;
}

std::vector<std::string> identifiers(ShardText& in, const std::string& what) {
  std::vector<std::string> names;
  in.array([&] { names.push_back(identifier(in, what)); });
  return names;
}

// The controllers of a hofa sweep: hofa, then at most one baseline.
std::vector<std::string> controllers(ShardText& in) {
  const std::size_t where = in.position();
  std::vector<std::string> names = in.strings();
  const bool valid = !names.empty() && names.size() <= 2 && names[0] == "hofa" &&
                     (names.size() == 1 || names[1] == "pid" || names[1] == "linear");
  if (!valid) in.fail_at(where, "the controllers of a hofa sweep are hofa and at most one of pid and linear");
  return names;
}

void require(const std::set<std::string>& given, const std::set<std::string>& needed, const std::string& name,
             const std::string& what) {
  for (const std::string& field : needed) {
    if (given.count(field) == 0) throw Error({name, 0, 0}, what + " has no '" + field + "'");
  }
}

RunOutcome outcome(ShardText& in, const std::string& name) {
  RunOutcome o;
  const std::set<std::string> given = in.object([&](const std::string& field, std::size_t where) {
    if (field == "diverged") {
      o.diverged = in.boolean();
    } else if (field == "finite") {
      o.finite = in.boolean();
    } else if (field == "steady_rms") {
      o.steady_rms = in.numbers(true, 0, kLargest, "a steady RMS");  // null where the run diverged
    } else if (field == "saturated_fraction") {
      o.saturated_fraction = in.numbers(false, 0, 1, "a saturated fraction");
    } else if (field == "authority_lost") {
      o.authority_lost = in.numbers(false, 0, 1, "a fraction of lost authority");
    } else {
      in.fail_at(where, "a trial's outcome has no field " + quoted_text(field));
    }
  });
  require(given, {"diverged", "finite", "steady_rms", "saturated_fraction", "authority_lost"}, name, "a trial's outcome");
  return o;
}

TrialRecord record(ShardText& in, const std::string& name) {
  TrialRecord r;
  const std::set<std::string> given = in.object([&](const std::string& field, std::size_t where) {
    if (field == "trial") {
      r.trial = in.whole(0, kMaxTrials - 1, "a trial");
    } else if (field == "outcomes") {
      in.array([&] { r.controllers.push_back(outcome(in, name)); });
    } else {
      in.fail_at(where, "a trial's record has no field " + quoted_text(field));
    }
  });
  require(given, {"trial", "outcomes"}, name, "a trial's record");
  return r;
}

// The fields of a shard, each read by its kind.
Shard fields(ShardText& in, const std::string& name) {
  Shard shard;
  SweepHeader& h = shard.header;
  long format = 0;
  const std::set<std::string> given = in.object([&](const std::string& field, std::size_t where) {
    if (field == "hofa_sweep_shard") {
      format = in.whole(1, 3, "the shard format");  // hofa writes it first: an older shard is said so at once
      const char* lacking = format == 1 ? "1, without the relative tolerance" : "2, without the loops' authority";
      if (format < 3) throw Error({name, 0, 0}, std::string("a shard of format ") + lacking + ": run the shard again");
    } else if (field == "model") {
      h.model = identifier(in, "the model name");
    } else if (field == "trials") {
      h.trials = in.whole(1, kMaxTrials, "trials");
    } else if (field == "shard") {
      const std::size_t at = in.position();
      shard.shard = in.string();
      if (shard.shard.find_first_not_of("0123456789/") != std::string::npos) in.fail_at(at, "the shard must be K/N");
    } else if (field == "settings") {
      const std::size_t at = in.position();
      h.settings = in.string();
      if (!is_printable_line(h.settings)) in.fail_at(at, "the settings must be one line of printable ASCII");
    } else if (field == "controllers") {
      h.controllers = controllers(in);
    } else if (field == "outputs") {
      h.outputs = identifiers(in, "an output");
    } else if (field == "inputs") {
      h.inputs = identifiers(in, "an input");
    } else if (field == "tolerance") {
      in.array([&] { h.tolerance.absolute.push_back(in.numbers(false, 0, kLargest, "a tolerance")); });
    } else if (field == "relative_tolerance") {  // null: a diverged ideal run
      in.array([&] { h.tolerance.relative.push_back(in.numbers(true, 0, kLargest, "a relative tolerance")); });
    } else if (field == "records") {
      in.array([&] { shard.records.push_back(record(in, name)); });
    } else {
      in.fail_at(where, "a shard has no field " + quoted_text(field));
    }
  });
  if (format != 3) throw Error({name, 0, 0}, kNotAShard);
  require(given, {"model", "trials", "shard", "settings", "controllers", "outputs", "inputs", "tolerance",
                  "relative_tolerance", "records"}, name, "the shard");
  return shard;
}

// Every list has the length the header gives it.
void check_lengths(const Shard& shard, const std::string& name) {
  const SweepHeader& h = shard.header;
  for (const auto* bounds : {&h.tolerance.absolute, &h.tolerance.relative}) {
    bool fit = bounds->size() == h.controllers.size();
    for (const std::vector<double>& row : *bounds) fit = fit && row.size() == h.outputs.size();
    if (!fit) throw Error({name, 0, 0}, "the tolerances need a row per controller and an entry per output");
  }
  for (const TrialRecord& r : shard.records) {
    const auto refuse = [&](const std::string& why) { throw Error({name, 0, 0}, "trial " + std::to_string(r.trial) + why); };
    if (r.controllers.size() != h.controllers.size()) refuse(" lacks a controller's outcome");
    for (const RunOutcome& o : r.controllers) {
      if (o.steady_rms.size() != h.outputs.size() || o.saturated_fraction.size() != h.inputs.size() ||
          o.authority_lost.size() != 3) {
        refuse(" has the wrong number of entries");
      }
      const double lost = o.authority_lost[0] + o.authority_lost[1] + o.authority_lost[2];  // of disjoint samples
      if (!(lost <= 1 + 1e-9)) refuse("'s fractions of lost authority add up to more than 1");
    }
  }
}

// The same numbers, null (NaN) where the other's is null: the tolerance of a controller whose
// ideal run diverged.
bool same_numbers(const std::vector<std::vector<double>>& a, const std::vector<std::vector<double>>& b) {
  const auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
  bool equal = a.size() == b.size();
  for (std::size_t i = 0; equal && i < a.size(); ++i) {
    equal = a[i].size() == b[i].size() && std::equal(a[i].begin(), a[i].end(), b[i].begin(), same);
  }
  return equal;
}

// The longest number hofa writes (%.17g).
constexpr double kLongestNumber = -2.2250738585072014e-308;

// Closes a descriptor when it goes out of scope.
struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

std::string file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a file";
}

[[noreturn]] void too_large(const std::string& path) {
  throw Error({path, 0, 0}, "the shard is larger than " + std::to_string(kMaxShardBytes >> 20) + " MiB");
}

}  // namespace

bool same_sweep(const SweepHeader& a, const SweepHeader& b) {
  return a.model == b.model && a.trials == b.trials && a.settings == b.settings && a.controllers == b.controllers &&
         a.outputs == b.outputs && a.inputs == b.inputs && same_numbers(a.tolerance.absolute, b.tolerance.absolute) &&
         same_numbers(a.tolerance.relative, b.tolerance.relative);
}

std::size_t max_shard_bytes(const SweepHeader& header, const std::string& shard, long trials) {
  TrialRecord longest;
  longest.trial = header.trials - 1;
  RunOutcome o;
  o.diverged = o.finite = false;
  o.steady_rms.assign(header.outputs.size(), kLongestNumber);
  o.saturated_fraction.assign(header.inputs.size(), kLongestNumber);
  o.authority_lost.assign(3, kLongestNumber);
  longest.controllers.assign(header.controllers.size(), o);
  const std::size_t none = shard_json(header, shard, {}).size();
  const std::size_t record = shard_json(header, shard, {longest}).size() - none + 1;  // and its comma
  return none + record * static_cast<std::size_t>(trials);
}

std::string read_shard_file(const std::string& path) {
  // Refused unopened where it is not a regular file (opening a device can act on it), and again
  // by the descriptor opened, should the path have changed in between. O_NONBLOCK: a FIFO put
  // there meanwhile does not block the open.
  struct stat s {};
  if (::stat(path.c_str(), &s) != 0) throw Error({path, 0, 0}, "cannot open the shard's records");
  if (!S_ISREG(s.st_mode)) throw Error({path, 0, 0}, "the shard's records must be a regular file, not " + file_kind(s.st_mode));
  const Descriptor file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC)};
  if (file.fd < 0 || ::fstat(file.fd, &s) != 0) throw Error({path, 0, 0}, "cannot open the shard's records");
  if (!S_ISREG(s.st_mode)) throw Error({path, 0, 0}, "the shard's records must be a regular file, not " + file_kind(s.st_mode));
  if (static_cast<std::size_t>(s.st_size) > kMaxShardBytes) too_large(path);  // a sparse file is refused unread
  std::string text;
  char chunk[1 << 16];
  for (;;) {
    const ssize_t got = ::read(file.fd, chunk, sizeof chunk);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) throw Error({path, 0, 0}, "cannot read the shard's records");
    if (got == 0) return text;
    text.append(chunk, static_cast<std::size_t>(got));
    if (text.size() > kMaxShardBytes) too_large(path);  // it grew while read
  }
}

Shard parse_shard(const std::string& name, const std::string& text) {
  if (text.size() > kMaxShardBytes) too_large(name);
  ShardText in(name, text);
  if (text.compare(in.position(), 1, "{") != 0) throw Error({name, 0, 0}, kNotAShard);
  Shard shard = fields(in, name);
  if (!in.ends()) in.fail("text after the shard's records");
  check_lengths(shard, name);
  return shard;
}

std::pair<SweepHeader, std::vector<TrialRecord>> merge_shards(const std::vector<std::string>& names,
                                                              std::vector<Shard> shards) {
  if (shards.empty()) throw Error({}, "no shard to merge");
  const SweepHeader& header = shards.front().header;
  std::map<long, TrialRecord> trials;
  for (std::size_t s = 0; s < shards.size(); ++s) {
    if (!same_sweep(shards[s].header, header)) {
      throw Error({names[s], 0, 0}, "a shard of another sweep (its model, trials, settings or tolerance differ from " +
                                        names.front() + "'s)");
    }
    for (TrialRecord& r : shards[s].records) {
      const long trial = r.trial;
      if (trial >= header.trials) throw Error({names[s], 0, 0}, "trial " + std::to_string(trial) + " is not one of the sweep's");
      if (!trials.emplace(trial, std::move(r)).second) {
        throw Error({names[s], 0, 0}, "trial " + std::to_string(trial) + " is in two shards");
      }
    }
  }
  if (static_cast<long>(trials.size()) != header.trials) {
    long missing = 0;
    while (trials.count(missing) != 0) ++missing;
    throw Error({}, "the shards hold " + std::to_string(trials.size()) + " of the " + std::to_string(header.trials) +
                        " trials (trial " + std::to_string(missing) + " is missing)");
  }
  std::vector<TrialRecord> records;
  records.reserve(trials.size());
  for (auto& [trial, record] : trials) records.push_back(std::move(record));
  return {shards.front().header, std::move(records)};
}

std::string merged_summary_json(const std::vector<std::pair<std::string, std::string>>& shards) {
  std::vector<std::string> names;
  std::vector<Shard> read;
  for (const auto& [name, text] : shards) names.push_back(name), read.push_back(parse_shard(name, text));
  const auto [header, records] = merge_shards(names, std::move(read));
  return sweep_json(header, summarize(records, header.controllers, header.tolerance));
}

}  // namespace hofa
