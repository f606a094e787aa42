// The spec's canonical text (spec.h): what its digest is of.
#include <map>
#include <set>
#include <sstream>

#include "spec/spec.h"

namespace hofa {

std::string canonical_text(const Spec& spec) {
  std::ostringstream out;
  const auto list = [&](const char* key, const std::vector<Text>& items) {
    out << key << ":";
    for (const auto& t : items) out << " [" << t.text << "]";
    out << "\n";
  };
  out << "name: " << spec.name.text << "\norder: " << spec.order << "\n";
  list("coordinates", spec.coordinates);
  list("inputs", spec.inputs);
  // In the spec's order: the layout of the parameter arrays.
  for (const auto& p : spec.parameters) out << "parameter " << p.name.text << " = " << p.value.text << "\n";
  for (const auto& c : spec.coordinates) {
    for (const auto& d : spec.dynamics)
      if (d.coordinate.text == c.text) out << "dynamics " << c.text << " = " << d.expression.text << "\n";
  }
  if (spec.manipulator) {
    for (const auto& row : spec.manipulator->mass_matrix) list("mass_matrix", row);
    list("bias", spec.manipulator->bias);
    for (const auto& row : spec.manipulator->input_matrix) list("input_matrix", row);
  }
  if (spec.partition) {
    list("z1", spec.partition->z1);
    list("z2", spec.partition->z2);
    list("uz1", spec.partition->uz1);
    list("uz2", spec.partition->uz2);
  }
  std::map<std::string, std::string> control;
  for (const auto& c : spec.control) {
    const std::string characteristic =
        c.bandwidth ? "bandwidth " + c.bandwidth->text + " shape " + (c.shape ? c.shape->text : "binomial") : c.characteristic.text;
    control[c.output.text] = "[" + characteristic + "] [" + (c.transfer ? c.transfer->text : "1") + "] [" +
                             (c.reference ? c.reference->text : c.csv ? "csv " + c.csv->file.text + " column " + c.csv->column.text : "0") +
                             "]" + (c.integral ? " integral" : "");
  }
  for (const auto& [output, design] : control) out << "control " << output << " = " << design << "\n";
  if (spec.simulation.duration) out << "duration " << *spec.simulation.duration << "\n";
  std::map<std::string, std::string> initial, units(spec.units.begin(), spec.units.end());
  for (const auto& i : spec.simulation.initial) initial[i.name.text] = i.value.text;
  for (const auto& [name, value] : initial) out << "initial " << name << " = " << value << "\n";
  for (const auto& [name, unit] : units) out << "unit " << name << " = " << unit << "\n";
  std::map<std::string, std::string> limits;
  for (const auto& l : spec.limits) limits[l.input.text] = "[" + l.lower.text + "] [" + l.upper.text + "]";
  for (const auto& [input, bounds] : limits) out << "limit " << input << " = " << bounds << "\n";
  if (spec.observer) {
    const Spec::Observer& o = *spec.observer;
    std::map<std::string, std::string> bandwidths;
    for (const auto& q : spec.coordinates) bandwidths[q.text] = o.bandwidth ? o.bandwidth->text : "";
    for (const auto& b : o.bandwidths) bandwidths[b.coordinate.text] = b.value.text;
    for (const auto& [q, value] : bandwidths) out << "observer bandwidth " << q << " = [" << value << "]\n";
    std::set<std::string> disturbances;
    for (const auto& d : o.disturbances) disturbances.insert(d.text);
    for (const auto& q : disturbances) out << "observer disturbance " << q << "\n";
    const int derivatives = o.derivatives ? std::stoi(o.derivatives->text) : 0;  // the reader checked it
    if (derivatives != 0) out << "observer derivatives " << derivatives << "\n";
  }
  if (spec.mission) {  // the waypoints in their order, each one's entries by name
    const Spec::Mission& m = *spec.mission;
    out << "mission minimize " << (m.minimize ? m.minimize->text : "snap") << " speed [" << (m.speed ? m.speed->text : "")
        << "]\n";
    for (const auto& w : m.waypoints) {
      std::map<std::string, std::string> values;
      for (const auto& v : w.values) values[v.name.text] = v.value.text;
      out << "waypoint t [" << (w.t ? w.t->text : "") << "] derivatives [" << (w.derivatives ? w.derivatives->text : "")
          << "]";
      for (const auto& [name, value] : values) out << " " << name << " = [" << value << "]";
      out << "\n";
    }
  }
  return out.str();
}

std::string plant_text(const Spec& spec) {
  if (!spec.plant) return "";
  std::ostringstream out;
  const Spec::Plant& p = *spec.plant;
  for (const auto& q : p.parameters) out << "plant parameter " << q.name.text << " = [" << q.value.text << "]\n";  // in order
  for (const auto& q : p.states) out << "plant state " << q.name.text << " = [" << q.value.text << "]\n";  // the layout
  std::map<std::string, std::string> dynamics, initial, lag;
  for (const auto& d : p.dynamics) dynamics[d.coordinate.text] = d.expression.text;
  for (const auto& i : p.initial) initial[i.name.text] = i.value.text;
  for (const auto& l : p.lag) lag[l.name.text] = l.value.text;
  for (const auto& [q, e] : dynamics) out << "plant dynamics " << q << " = [" << e << "]\n";
  for (const auto& [name, e] : initial) out << "plant initial " << name << " = [" << e << "]\n";
  for (const auto& [input, e] : lag) out << "plant lag " << input << " = [" << e << "]\n";
  return out.str();
}

}  // namespace hofa
