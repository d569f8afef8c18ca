#include "engine/control/linear_model_io.h"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "engine/lang/diagnostics.h"
#include "engine/lang/number_text.h"

namespace pneumo::control {

namespace {

using nlohmann::json;

Eigen::MatrixXd matrix(const json& j, const std::string& key, std::size_t rowsWanted,
                       std::size_t colsWanted, const std::string& path) {
  if (!j.contains(key) || !j[key].is_array())
    throw lang::ModelError({}, path + ": no \"" + key + "\" matrix");
  const json& m = j[key];
  if (m.size() != rowsWanted) {
    throw lang::ModelError({}, path + ": \"" + key + "\" has " + std::to_string(m.size()) +
                                   " rows, " + std::to_string(rowsWanted) + " expected");
  }
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rowsWanted), static_cast<Eigen::Index>(colsWanted));
  for (std::size_t i = 0; i < rowsWanted; ++i) {
    if (!m[i].is_array() || m[i].size() != colsWanted) {
      throw lang::ModelError({}, path + ": row " + std::to_string(i + 1) + " of \"" + key +
                                     "\" does not have " + std::to_string(colsWanted) + " numbers");
    }
    for (std::size_t k = 0; k < colsWanted; ++k) {
      if (!m[i][k].is_number())
        throw lang::ModelError({}, path + ": \"" + key + "\" holds something that is not a number");
      out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = m[i][k].get<double>();
    }
  }
  return out;
}

std::vector<std::string> names(const json& j, const std::string& key, const std::string& path) {
  if (!j.contains(key) || !j[key].is_array())
    throw lang::ModelError({}, path + ": no \"" + key + "\" list of names");
  std::vector<std::string> out;
  for (const json& n : j[key]) {
    if (!n.is_string())
      throw lang::ModelError({}, path + ": \"" + key + "\" holds something that is not a name");
    out.push_back(n.get<std::string>());
  }
  return out;
}

// A Modelica identifier for a dotted variable name (dots, brackets and commas become _).
std::string identifier(const std::string& prefix, const std::string& name) {
  std::string id = prefix;
  for (char c : name) id += std::isalnum(static_cast<unsigned char>(c)) || c == '_' ? c : '_';
  while (id.size() > prefix.size() && id.back() == '_') id.pop_back();
  return id;
}

std::vector<std::string> identifiers(const std::string& prefix,
                                     const std::vector<std::string>& names,
                                     std::set<std::string>& used) {
  std::vector<std::string> ids;
  for (const std::string& n : names) {
    std::string id = identifier(prefix, n);
    for (int k = 2; used.count(id); ++k) id = identifier(prefix, n) + "_" + std::to_string(k);
    used.insert(id);
    ids.push_back(id);
  }
  return ids;
}

// sum_j m(i, j) v_j without the zero terms ("0" when all are zero).
std::string linearCombination(const Eigen::MatrixXd& m, Eigen::Index i,
                              const std::vector<std::string>& v) {
  std::string text;
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    if (m(i, j) == 0.0) continue;
    text += (text.empty() ? "" : " + ") + std::string("(") + lang::roundTripNumber(m(i, j)) + ")*" +
            v[static_cast<std::size_t>(j)];
  }
  return text.empty() ? "0" : text;
}

std::string quoted(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '"' ? std::string("\\\"") : std::string(1, c);
  return out;
}

}  // namespace

std::string linearModelJson(const LinearModel& lin) {
  // One key per line and one matrix row per line; nlohmann writes each double with the
  // shortest text that reads back as the same number. (+ 0.0 writes -0 as 0.)
  auto matrixText = [](const Eigen::MatrixXd& m) {
    if (m.rows() == 0) return std::string("[]");
    std::string text = "[\n";
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      json row = json::array();
      for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j) + 0.0);
      text += "    " + row.dump() + (i + 1 < m.rows() ? ",\n" : "\n");
    }
    return text + "  ]";
  };
  std::string text = "{\n";
  text += "  \"model\": " + json(lin.model).dump() + ",\n";
  text += "  \"time\": " + json(lin.time).dump() + ",\n";
  text += "  \"states\": " + json(lin.states).dump() + ",\n";
  text += "  \"inputs\": " + json(lin.inputs).dump() + ",\n";
  text += "  \"outputs\": " + json(lin.outputs).dump() + ",\n";
  text += "  \"A\": " + matrixText(lin.A) + ",\n";
  text += "  \"B\": " + matrixText(lin.B) + ",\n";
  text += "  \"C\": " + matrixText(lin.C) + ",\n";
  text += "  \"D\": " + matrixText(lin.D) + ",\n";
  text += "  \"operating_point\": {\n";
  text += "    \"time\": " + json(lin.time).dump() + ",\n";
  text += "    \"states\": " + json(lin.stateValues).dump() + ",\n";
  text += "    \"derivatives\": " + json(lin.stateDerivatives).dump() + ",\n";
  text += "    \"inputs\": " + json(lin.inputValues).dump() + ",\n";
  text += "    \"outputs\": " + json(lin.outputValues).dump() + "\n";
  text += "  }\n}\n";
  return text;
}

LinearModel readLinearModel(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw lang::ModelError({}, "cannot read '" + path + "'");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw lang::ModelError(
        {}, path + ": not a linear model written by pneumo linearize (" + e.what() + ")");
  }
  if (!j.is_object())
    throw lang::ModelError({}, path + ": not a linear model written by pneumo linearize");
  LinearModel lin;
  if (j.contains("model") && j["model"].is_string()) lin.model = j["model"].get<std::string>();
  if (j.contains("time") && j["time"].is_number()) lin.time = j["time"].get<double>();
  lin.states = names(j, "states", path);
  lin.inputs = names(j, "inputs", path);
  lin.outputs = names(j, "outputs", path);
  const std::size_t ns = lin.states.size(), nu = lin.inputs.size(), ny = lin.outputs.size();
  lin.A = matrix(j, "A", ns, ns, path);
  lin.B = matrix(j, "B", ns, nu, path);
  lin.C = matrix(j, "C", ny, ns, path);
  lin.D = matrix(j, "D", ny, nu, path);
  if (j.contains("operating_point") && j["operating_point"].is_object()) {
    const json& op = j["operating_point"];
    auto values = [&](const char* key, std::size_t size, std::vector<double>& out) {
      if (op.contains(key) && op[key].is_array() && op[key].size() == size)
        out = op[key].get<std::vector<double>>();
    };
    values("states", ns, lin.stateValues);
    values("derivatives", ns, lin.stateDerivatives);
    values("inputs", nu, lin.inputValues);
    values("outputs", ny, lin.outputValues);
  }
  return lin;
}

std::string linearModelModelica(const LinearModel& lin, const std::string& name) {
  std::set<std::string> used;
  const std::vector<std::string> x = identifiers("dx_", lin.states, used);
  const std::vector<std::string> u = identifiers("du_", lin.inputs, used);
  const std::vector<std::string> y = identifiers("dy_", lin.outputs, used);
  auto at = [](const std::vector<double>& v, std::size_t k) {
    return k < v.size() ? lang::roundTripNumber(v[k]) : std::string("?");
  };
  std::ostringstream out;
  out << "// The linearisation of " << lin.model << " at t = " << lang::roundTripNumber(lin.time)
      << " (pneumo linearize): deviations from the operating point,\n"
      << "// der(dx) = A dx + B du, dy = C dx + D du.\n";
  out << "model " << name << " \"" << quoted(lin.model)
      << " linearised at t = " << lang::roundTripNumber(lin.time) << "\"\n";
  for (std::size_t k = 0; k < u.size(); ++k) {
    out << "  input Real " << u[k] << "(start = 0) \"" << quoted(lin.inputs[k]) << " - "
        << at(lin.inputValues, k) << "\";\n";
  }
  for (std::size_t k = 0; k < x.size(); ++k) {
    out << "  Real " << x[k] << "(start = 0, fixed = true) \"" << quoted(lin.states[k]) << " - "
        << at(lin.stateValues, k) << "\";\n";
  }
  for (std::size_t k = 0; k < y.size(); ++k) {
    out << "  output Real " << y[k] << " \"" << quoted(lin.outputs[k]) << " - "
        << at(lin.outputValues, k) << "\";\n";
  }
  out << "equation\n";
  for (Eigen::Index i = 0; i < lin.A.rows(); ++i) {
    std::string ax = linearCombination(lin.A, i, x), bu = linearCombination(lin.B, i, u);
    out << "  der(" << x[static_cast<std::size_t>(i)] << ") = " << ax
        << (bu == "0" ? "" : " + " + bu) << ";\n";
  }
  for (Eigen::Index i = 0; i < lin.C.rows(); ++i) {
    std::string cx = linearCombination(lin.C, i, x), du = linearCombination(lin.D, i, u);
    out << "  " << y[static_cast<std::size_t>(i)] << " = " << cx << (du == "0" ? "" : " + " + du)
        << ";\n";
  }
  out << "end " << name << ";\n";
  return out.str();
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string partial = path + ".part";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw lang::ModelError({}, "cannot write '" + partial + "'");
    out << text;
    out.flush();
    if (!out) {
      std::remove(partial.c_str());
      throw lang::ModelError({}, "writing '" + partial + "' failed");
    }
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0) {
    std::remove(partial.c_str());
    throw lang::ModelError({}, "cannot rename '" + partial + "' to '" + path + "'");
  }
}

}  // namespace pneumo::control
