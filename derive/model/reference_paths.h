// The references given as data, not as expressions of t (docs/spec.md "mission", "reference"):
// per output, a path through a mission's waypoints (mission.h) or through a CSV file's samples,
// each a piecewise polynomial (numerics/path_design.h) that the law reads at run time.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <hofa/path_design.h>

#include "model/model.h"
#include "spec/spec.h"

namespace hofa {

// Per output (the law's order); empty where no output has one.
using ReferencePaths = std::vector<std::optional<PiecewisePolynomial>>;

// The bounds on a reference's CSV file, which is untrusted input as the spec is.
struct CsvLimits {
  std::size_t bytes = 16 << 20;
  std::size_t rows = 100000;
};

// The interpolating spline through the samples (t[i], values[i]): degree 7, minimizing the
// squared integral of the 4th derivative, C^6 at every sample, free at the ends and continued
// beyond as its Taylor polynomial (hofa_path): continuous in every jet a law reads up to 7.
// Throws hofa::Error without a place (the caller gives it one) for t and values of different
// lengths, fewer than 4 samples, a number that is not finite or times that do not increase.
[[nodiscard]] PiecewisePolynomial sampled_reference(const std::vector<double>& t, const std::vector<double>& values);

// `csv`'s column through its samples: sampled_reference of its t and that column. The file is
// the spec's directory's (no absolute path, no `..`, no link followed); it holds a header of
// names (one of them t, increasing) and rows of numbers. Throws hofa::Error at FILE:ROW:COL
// for a bad cell, at the spec's entry for a file it cannot use.
[[nodiscard]] PiecewisePolynomial read_csv_reference(const Spec& spec, const Spec::Control::Csv& csv,
                                                     const CsvLimits& limits = {});

struct Mission;
// The mission's paths and the CSV references, per output of `outputs`; empty where neither.
// A law that reads `jets` reference jets needs jets - 1 <= 6 of a CSV reference.
[[nodiscard]] ReferencePaths reference_paths(const Spec& spec, const std::vector<std::string>& outputs, int jets,
                                             const Mission* mission);

}  // namespace hofa
