// Compiles a derived law, in the C target's form, into a shared object with the system C++
// compiler's driver (as C: nothing to parse but the law), cached by the
// SHA-256 of the generated sources (which carry the tool version), so that a second `hofa sim`
// of a spec with the same code reuses it: the law is derived with law_options(), which embed
// none of the values that only enter its arithmetic (parameters, gains, the spec's digest), and
// hofa sim passes those at run time, so an edit of them compiles nothing while any change of the
// code (a parameter evaluated into P or Q included) or of the compiler's arguments changes the
// key (not $CXX: a cache serves one compiler). The cache trusts nothing it finds
// (SECURITY.md): its directories must be the caller's and private, no link is followed, every
// object is built in a private staging directory and published whole with its SHA-256 beside
// it, and an object is loaded only after its bytes, read through the descriptor that is then
// loaded, match that hash; a missing, truncated, corrupt or foreign object is rebuilt.
#pragma once

#include <memory>
#include <string>

#include <hofa/process.h>

#include "pipeline/pipeline.h"

namespace hofa {

// The two forms of the compiled law: the C target's (fast to compile; the runtime's loop runs
// it), or the C++ header's with its fused sampled_run (about 2 s more to compile, a third less
// time a sample: for long sweeps).
enum class LawForm { c, fused };

// The emit options of the law hofa sim and sweep compile in that form: the code alone
// (values_at_run_time), in C with its references apart, or the C++ header.
[[nodiscard]] EmitOptions law_options(LawForm form = LawForm::c);

struct CompiledLaw {
  std::string shared_object;  // where it lies in the cache, for messages
  std::string load_path;      // /proc/self/fd/N: the verified file itself, for dlopen
  std::shared_ptr<int> descriptor;  // keeps load_path valid
  bool from_cache = false;
  bool code_from_cache = false;        // compiled, but the code's object was cached
  bool references_from_cache = false;  // and the references' too (only the link ran)
  std::string rebuilt_because;  // why a cached object was not used, "" if there was none
  double compile_seconds = 0;
};

// The cache directory: $HOFA_CACHE_DIR, else $XDG_CACHE_HOME/hofa, else ~/.cache/hofa, else
// $TMPDIR/hofa-cache-<uid> (else /tmp/...).
[[nodiscard]] std::string law_cache_directory();

// Throws hofa::Error with the compiler's output if compilation fails, and naming the
// directory if the cache is not private to the caller.
// The pipeline must have been derived with law_options(form).
[[nodiscard]] CompiledLaw compile_law(const Pipeline& pipeline, LawForm form = LawForm::c);

// The key of what is compiled from `files` by `arguments` with $CXX: the compiler's identity (its
// words, its program's path and bytes, what it answers to --version and -dumpmachine, asked once
// a process), the arguments, the files' names and bytes (which carry the tool version and change
// with the generator); each changed alone changes the key.
[[nodiscard]] std::string law_cache_key(const std::vector<const GeneratedFile*>& files,
                                        const std::vector<std::string>& arguments);

// The instruction-set lines of a /proc/cpuinfo text that key a law built with -march=native:
// x86's "flags", aarch64's "Features", each distinct line once; "" if it has none.
[[nodiscard]] std::string processor_flags(const std::string& cpuinfo);

// The budget of every compile of a law (a spec that derives within its budget can still keep a
// compiler busy for minutes): wall time and memory, 300 s and 4096 MiB by default; the CLI's
// --compile-time-limit and --compile-memory-limit set them for the process.
[[nodiscard]] ProcessLimits& compile_limits();

// The SHA-256 of `bytes`, in hex.
[[nodiscard]] std::string sha256_hex(const std::string& bytes);

}  // namespace hofa
