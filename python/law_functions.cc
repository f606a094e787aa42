// hofa._hofa's law functions: each of law_abi.h's, on numpy arrays, with the spec's parameters
// and gains by default.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include "module.h"

namespace hofa::python {

// The law functions, each `name(arrays..., parameters=None, gains=None, margin=...)` returning u or
// the function's result as an array (law_abi.h).
void define_law(py::module_& m) {
  using L = CompiledLawObject;
  const double margin = detail::kDefaultGuardMargin;
  py::class_<L> law(m, "Law", "A control law compiled by hofa's cache (hofa.compile).");
  law.def_property_readonly("model", [](const L& l) { return l.law().model(); })
      .def_property_readonly("spec_path", [](const L& l) { return l.pipeline().spec.path; })
      .def_property_readonly("method", [](const L& l) { return std::string(l.c().method); })
      .def_property_readonly("order", [](const L& l) { return l.c().order; })
      .def_property_readonly("state_names", [](const L& l) { return l.law().state_names(); })
      .def_property_readonly("coordinate_names", [](const L& l) { return l.pipeline().model.coordinate_names; })
      .def_property_readonly("input_names", [](const L& l) { return l.law().input_names(); })
      .def_property_readonly("output_names", [](const L& l) { return l.law().output_names(); })
      .def_property_readonly("parameter_names", [](const L& l) { return l.law().parameter_names(); })
      .def_property_readonly("gain_names", [](const L& l) { return names(l.c().gain_names, l.c().gains); })
      .def_property_readonly("singularity_names",
                             [](const L& l) { return names(l.c().singularity_names, l.c().singularities); })
      .def_property_readonly("disturbance_names",
                             [](const L& l) {
                               const int count = l.c().disturbance_jets > 0 ? l.c().disturbances / l.c().disturbance_jets : 0;
                               return names(l.c().disturbance_names, count);
                             })
      .def_property_readonly("parameters", [](const L& l) { return Eigen::VectorXd(l.settings().parameters); },
                             "the spec's parameter values, in parameter_names' order")
      .def_property_readonly("gains", [](const L& l) { return Eigen::VectorXd(l.settings().gains); },
                             "the closed-loop design's a_0..a_(d-1), b_0..b_p per output")
      .def_property_readonly("input_lower", [](const L& l) { return Eigen::VectorXd(l.settings().input_lower); })
      .def_property_readonly("input_upper", [](const L& l) { return Eigen::VectorXd(l.settings().input_upper); })
      .def_property_readonly("initial_state", [](const L& l) { return initial_state(l.pipeline()); })
      .def_property_readonly("summary", [](const L& l) { return summary(l.pipeline()); })
      .def_property_readonly("from_cache", [](const L& l) { return l.compiled().from_cache; },
                             "whether the compiled law was found in hofa's cache (else it was compiled)")
      .def_property_readonly("shared_object", [](const L& l) { return l.compiled().shared_object; },
                             "the compiled law's file in hofa's cache")
      .def_readonly("guard_activations", &L::guard_activations, "guard activations of the last law call (Remark 3)")
      .def("reference_jets", [](const L& l, double t) {
        Array r = output({l.c().outputs, l.law().reference_columns()});
        l.c().reference_jets(t, r.mutable_data());
        return r;
      }, py::arg("t"), "r(o, k) = r_o^(k)(t), outputs x reference jets (and, with integral action, a last column "
                       "of the integrals xi_o, 0 here)")
      .def("outputs_of", [](const L& l, const py::handle& s) {
        const Array state = l.state(s);
        return l.law().outputs_of(Eigen::Map<const Eigen::VectorXd>(state.data(), l.c().state_size));
      }, py::arg("state"), "y = C q")
      .def("plant", [](const L& l, const py::handle& s, const py::handle& u, const py::handle& p) {
        const Array state = l.state(s), input = argument(u, {l.c().inputs}, "input"), parameters = l.parameters(p);
        Array ds = output({l.c().state_size});
        l.c().plant(state.data(), input.data(), parameters.data(), ds.mutable_data());
        return ds;
      }, py::arg("state"), py::arg("input"), py::arg("parameters") = py::none(), "ds/dt of the plant, eq. (2)")
      .def("plant_parts", [](const L& l, const py::handle& s, const py::handle& p) {
        const Array state = l.state(s), parameters = l.parameters(p);
        Array parts = output({l.c().state_size, 1 + l.c().inputs});
        l.c().plant_parts(state.data(), parameters.data(), parts.mutable_data());
        return parts;
      }, py::arg("state"), py::arg("parameters") = py::none(), "[drift, B]: ds/dt = parts[:, 0] + parts[:, 1:] u")
      .def("input_map_at", [](L& l, const py::handle& p, double margin) {
        const auto& f = l.function(l.c().input_map_at, "input_map_at");
        require_positive(margin, "margin");
        const Array parameters = l.parameters(p);
        Array map = output({l.c().inputs, l.c().inputs});
        l.guard_activations = f(parameters.data(), margin, map.mutable_data());
        return map;
      }, py::arg("parameters") = py::none(), py::arg("margin") = margin, "P of u = P u_z")
      .def("observer_step", [](const L& l, const py::handle& e, const py::handle& q, const py::handle& u, double h,
                                 const py::handle& p) {
        const auto& f = l.function(l.c().observer_step, "observer");
        require_positive(h, "h");
        const int size = l.c().state_size + l.c().disturbances;
        const Array estimate = argument(e, {size}, "estimate"), measured = argument(q, {l.c().coordinates}, "measured"),
                    input = argument(u, {l.c().inputs}, "input"), parameters = l.parameters(p);
        Array next = output({size});
        f(estimate.data(), measured.data(), input.data(), parameters.data(), h, next.mutable_data());
        return next;
      }, py::arg("estimate"), py::arg("measured"), py::arg("input"), py::arg("h"), py::arg("parameters") = py::none(),
         "the observer's estimate (state, disturbances) one sample h later");
  // The laws of (state, reference, ..., parameters, gains, margin).
  using Law3 = int (*)(const double*, const double*, const double*, const double*, double, double*);
  const auto law3 = [&](const char* name, Law3 hofa_law_v1::*member, int hofa_law_v1::*size, const char* doc) {
    law.def(name, [member, size, name](L& l, const py::handle& s, const py::handle& r, const py::handle& p,
                                      const py::handle& g, double margin) {
      const auto& f = l.function(l.c().*member, name);
      require_positive(margin, "margin");
      const Array state = l.state(s), reference = l.reference(r), parameters = l.parameters(p), gains = l.gains(g);
      Array result = output({l.c().*size});
      l.guard_activations = f(state.data(), reference.data(), parameters.data(), gains.data(), margin, result.mutable_data());
      return result;
    }, py::arg("state"), py::arg("reference"), py::arg("parameters") = py::none(), py::arg("gains") = py::none(),
       py::arg("margin") = margin, doc);
  };
  law3("exact_law", &hofa_law_v1::exact_law, &hofa_law_v1::inputs, "u of the exact law (docs/design.md §2)");
  law3("leftover_law", &hofa_law_v1::leftover_law, &hofa_law_v1::uz1, "u_z1 = alpha, eq. (41)");
  law3("output_jets", &hofa_law_v1::output_jets, &hofa_law_v1::output_jet_count,
       "y_o^(0~d_o-1) per output along the exact closed loop");
  law.def("singularity_measures", [](const L& l, const py::handle& s, const py::handle& r, const py::handle& p,
                                     const py::handle& g, double margin) {
    require_positive(margin, "margin");
    const Array state = l.state(s), reference = l.reference(r), parameters = l.parameters(p), gains = l.gains(g);
    Array measures = output({l.c().singularities});
    l.c().singularity_measures(state.data(), reference.data(), parameters.data(), gains.data(), margin,
                               measures.mutable_data());
    return measures;
  }, py::arg("state"), py::arg("reference"), py::arg("parameters") = py::none(), py::arg("gains") = py::none(),
     py::arg("margin") = margin, "the divisors the laws guard (Remark 3), in singularity_names' order");
  law.def("paper_law", [](L& l, const py::handle& s, const py::handle& j, const py::handle& r, const py::handle& p,
                          const py::handle& g, double margin) {
    const auto& f = l.function(l.c().paper_law, "paper_law");
    require_positive(margin, "margin");
    const Array state = l.state(s), jets = argument(j, {l.c().uz1, l.c().order + 1}, "uz1_jets"),
                reference = l.reference(r), parameters = l.parameters(p), gains = l.gains(g);
    Array uz2 = output({l.c().uz2});
    l.guard_activations = f(state.data(), jets.data(), reference.data(), parameters.data(), gains.data(), margin,
                            uz2.mutable_data());
    return uz2;
  }, py::arg("state"), py::arg("uz1_jets"), py::arg("reference"), py::arg("parameters") = py::none(),
     py::arg("gains") = py::none(), py::arg("margin") = margin, "u_z2 of eq. (33) from given u_z1 jets");
  law.def("saturated_law", [](L& l, const py::handle& s, const py::handle& r, const py::handle& lo,
                              const py::handle& hi, const py::handle& p, const py::handle& g, double margin) {
    const auto& f = l.function(l.c().saturated_law, "saturated_law");
    require_positive(margin, "margin");
    const Array state = l.state(s), reference = l.reference(r), lower = argument(lo, {l.c().uz1}, "uz1_lower"),
                upper = argument(hi, {l.c().uz1}, "uz1_upper"), parameters = l.parameters(p), gains = l.gains(g);
    Array u = output({l.c().inputs});
    l.guard_activations = f(state.data(), reference.data(), parameters.data(), gains.data(), lower.data(), upper.data(),
                            margin, u.mutable_data());
    return u;
  }, py::arg("state"), py::arg("reference"), py::arg("uz1_lower"), py::arg("uz1_upper"),
     py::arg("parameters") = py::none(), py::arg("gains") = py::none(), py::arg("margin") = margin,
     "u of the exact law with u_z1 held within [uz1_lower, uz1_upper]");
  law.def("rejecting_law", [](L& l, const py::handle& s, const py::handle& r, const py::handle& d,
                              const py::handle& p, const py::handle& g, double margin) {
    const auto& f = l.function(l.c().rejecting_law, "rejecting_law");
    require_positive(margin, "margin");
    const Array state = l.state(s), reference = l.reference(r),
                disturbances = argument(d, {l.c().disturbances}, "disturbances"), parameters = l.parameters(p),
                gains = l.gains(g);
    Array u = output({l.c().inputs});
    l.guard_activations = f(state.data(), reference.data(), parameters.data(), gains.data(), disturbances.data(), margin,
                            u.mutable_data());
    return u;
  }, py::arg("state"), py::arg("reference"), py::arg("disturbances"), py::arg("parameters") = py::none(),
     py::arg("gains") = py::none(), py::arg("margin") = margin,
     "u of the exact law that cancels the given disturbance jets");
}

}  // namespace hofa::python
