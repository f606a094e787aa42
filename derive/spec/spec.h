// The model spec as written (docs/design.md §4): names, expression texts and where each stands in
// the YAML file. Only shape is checked here (keys, types, duplicates); the meaning of the
// expressions is checked when the model is built (model.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <hofa/error.h>

namespace hofa {

// A scalar of the spec (a name or an expression) and where it stands.
struct Text {
  std::string text;
  SourceLocation where;
};

struct Spec {
  std::string path;
  std::string source;  // the file's bytes, for cache keys and the generated preamble
  Text name;
  int order = 0;  // m
  SourceLocation order_where;
  std::vector<Text> coordinates;  // q
  std::vector<Text> inputs;       // u
  struct Parameter {
    Text name;
    Text value;  // a constant expression
  };
  std::vector<Parameter> parameters;
  struct Dynamics {
    Text coordinate;
    Text expression;  // q_i^(m)
  };
  std::vector<Dynamics> dynamics;

  // Instead of `dynamics`, for order 2: M(q) q'' + h(q, q') = S u, so that nobody writes M^-1
  // by hand; q'' = M^-1 (S u - h) is formed symbolically (adjugate over determinant).
  struct Manipulator {
    SourceLocation where;
    std::vector<std::vector<Text>> mass_matrix;   // n x n
    std::vector<Text> bias;                       // n
    std::vector<std::vector<Text>> input_matrix;  // n x r; empty: identity (r = n)
  };
  std::optional<Manipulator> manipulator;

  // z = Q q and u_z = P^-1 u as constant linear combinations (Sec. III).
  struct Partition {
    SourceLocation where;
    std::vector<Text> z1, z2, uz1, uz2;
  };
  std::optional<Partition> partition;

  struct Control {
    Text output;
    Text characteristic;               // polynomial in s; with a bandwidth, where that is
    std::optional<Text> bandwidth;     // rad/s: the characteristic formed from it (model/shapes.h)
    std::optional<Text> shape;         // binomial (default), butterworth, bessel, itae
    std::optional<Text> transfer;      // default 1
    std::optional<Text> reference;     // expression in t, default 0
    std::optional<SourceLocation> integral;  // where `integral: true` asks for integral action
    struct Csv {                       // reference: {csv: FILE, column: NAME}, data instead
      SourceLocation where;
      Text file;    // relative to the spec's directory
      Text column;  // beside the file's column t
    };
    std::optional<Csv> csv;
  };
  SourceLocation control_where;
  std::vector<Control> control;

  // A mission (docs/spec.md "mission"): the references of some outputs as one path through
  // jointly timed waypoints (model/mission.h solves it). Shape only here.
  struct Mission {
    SourceLocation where;
    std::optional<Text> minimize;  // the derivative whose squared integral is least: snap by default
    std::optional<Text> speed;     // times from the distances between waypoints, instead of t
    struct Waypoint {
      SourceLocation where;
      std::optional<Text> t;
      std::optional<Text> derivatives;  // rest (every derivative the path keeps is 0; the ends' default) or free
      struct Value {
        Text name;   // an output, with primes for a derivative (x')
        Text value;  // a constant expression of the parameters
      };
      std::vector<Value> values;
    };
    std::vector<Waypoint> waypoints;
  };
  std::optional<Mission> mission;

  struct Initial {
    Text name;  // a coordinate with primes, `x'`
    Text value;
  };
  struct Simulation {
    std::optional<double> duration;
    std::vector<Initial> initial;
  } simulation;
  std::vector<std::pair<std::string, std::string>> units;  // optional: name -> unit, for plots
  struct Limit {
    Text input;
    Text lower, upper;  // expressions of the parameters
  };
  std::vector<Limit> limits;  // optional: input -> [lower, upper] at the plant's input
  // Where a run may go (docs/spec.md "envelope"): a state entry (x, x') and its [lower, upper],
  // expressions of the parameters; a run that leaves it ends as a failure. Not part of the law
  // (canonical_text leaves it out).
  struct Bound {
    Text entry;
    Text lower, upper;
  };
  std::vector<Bound> envelope;

  // An extended-state observer (docs/design.md §2 "The observer"): its bandwidth in rad/s, one
  // for every coordinate or one per coordinate, and the coordinates whose dynamics get a lumped
  // disturbance d (with `derivatives` of its derivatives, the next zero; d' = 0 by default) that
  // the observer estimates and the rejecting law cancels.
  struct Observer {
    SourceLocation where;
    std::optional<Text> bandwidth;  // every coordinate's
    struct Bandwidth {
      Text coordinate;
      Text value;
    };
    std::vector<Bandwidth> bandwidths;  // per coordinate, instead: every coordinate once
    std::vector<Text> disturbances;
    std::optional<Text> derivatives;  // of each disturbance estimated (an integer; default 0)
  };
  std::optional<Observer> observer;

  // The spec mapped onto an MJCF model (docs/spec.md "mujoco"), for `hofa check --plant mujoco`
  // and `hofa sim --plant mujoco`: a plant nobody derived with hofa. It is not part of the law
  // (canonical_text leaves it out).
  struct Mujoco {
    SourceLocation where;
    Text model;  // the MJCF file, relative to the spec's directory
    struct Coordinate {
      Text coordinate;              // of the spec
      Text joint;                   // a slide, hinge or free joint of the model
      std::optional<Text> part;     // of a free joint: x, y, z, roll, pitch or yaw (ZYX angles)
      std::optional<Text> sign;     // q = sign * p + offset (p: qpos, or the part): 1 (default) or -1
      std::optional<Text> offset;   // a constant expression, default 0
    };
    std::vector<Coordinate> coordinates;  // every coordinate once
    struct Actuator {
      Text name;     // an actuator of the model
      Text control;  // its ctrl: an expression of the state, inputs, parameters, constants and quantities
    };
    std::vector<Actuator> actuators;  // every actuator of the model
    SourceLocation actuators_where;
    std::vector<Parameter> constants;  // named numbers of the actuators' expressions (a mixer's)
    std::vector<Parameter> quantities;  // named expressions (as parameters are), in order: a mixer's steps
  };
  std::optional<Mujoco> mujoco;

  // The plant a run flies in place of `dynamics:` (docs/spec.md "The flown plant"): the same coordinates
  // and inputs, other or extra terms, extra states (actuator dynamics) and parameters of its own.
  // The world the law meets, not part of the law (canonical_text leaves it out).
  struct Plant {
    SourceLocation where;
    std::vector<Dynamics> dynamics;     // q_i^(m) of the coordinates it gives; the others the model's
    std::vector<Parameter> states;      // an extra state: its name, its derivative
    std::vector<Parameter> initial;     // a state's value at the start (default 0)
    std::vector<Parameter> parameters;  // the plant's own, constants
    std::vector<Parameter> lag;         // an input: the time constant of its first-order lag
  };
  std::optional<Plant> plant;
};

// The spec's meaning as text, independent of what carries none: comments, layout, and the
// order of YAML keys, dynamics entries, control entries and units. The parameters keep the
// spec's order, which is the layout of the parameter arrays. Its digest identifies a law (a
// cosmetic edit or a reordering of what carries no meaning keeps the generated code
// byte-identical).
[[nodiscard]] std::string canonical_text(const Spec& spec);
// The plant: section's meaning likewise ("" without one): what a sweep's header says it flew.
[[nodiscard]] std::string plant_text(const Spec& spec);

// The longest model name (or `hofa derive --name`): the longest file hofa names after it, the
// law cache's objects/<name>-references-<32 hex>.sha256, is 51 characters longer, and a file name
// holds 255 (NAME_MAX); 64 leaves room.
inline constexpr std::size_t kMaxModelName = 64;

// Why an identifier cannot name a model's files, as the end of "the model name ..." ("'plugin'
// is reserved ..."), or empty: law_abi and plugin are the names of hofa's own files beside the
// model's where its law is compiled (law_abi.h, plugin.c, plugin.cc), the stems of generated
// C locals (s, p, d, r, k, u, w, l, uz1, uz2, innovation, alpha: s_<coordinate> would meet
// s_<function>) are reserved, and a name past kMaxModelName characters makes file names no file
// system holds.
[[nodiscard]] std::string model_name_problem(const std::string& name);

// Reads and shape-checks a spec file. Throws hofa::Error.
[[nodiscard]] Spec read_spec(const std::string& path);
// The same from text already in memory; `path` is used in messages.
[[nodiscard]] Spec parse_spec(const std::string& source, const std::string& path);

}  // namespace hofa
