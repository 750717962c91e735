// wavefit model: loads a URDF model (optionally with a marker set and scales), prints a summary
// of it, or, with --q, the marker positions for each configuration of a trajectory file.

#include <gflags/gflags.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/io/csv.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/marker_set.h"
#include "kinematics/model.h"
#include "kinematics/scaling.h"
#include "kinematics/urdf_loader.h"
#include "tools/cli/command.h"
#include "tools/cli/flags.h"

DEFINE_string(q,
              "",
              "Configurations CSV with header time,<dof names> (radians, metres): print the "
              "marker positions (time,marker,x,y,z in metres, world frame) for each row.");

namespace wavefit::tools {
namespace {

const char kName[] = "model";

std::string FormatLimits(const kinematics::JointLimits& l, kinematics::JointType type) {
  const bool prismatic = type == kinematics::JointType::kPrismatic;
  char buffer[160];
  std::string text;
  if (l.has_position) {
    std::snprintf(
        buffer, sizeof(buffer), "[%.4g, %.4g] %s", l.lower, l.upper, prismatic ? "m" : "rad");
    text += buffer;
  } else {
    text += "unlimited";
  }
  if (l.has_velocity) {
    std::snprintf(
        buffer, sizeof(buffer), ", velocity %.4g %s", l.velocity, prismatic ? "m/s" : "rad/s");
    text += buffer;
  }
  if (l.has_effort) {
    std::snprintf(buffer, sizeof(buffer), ", effort %.4g %s", l.effort, prismatic ? "N" : "N m");
    text += buffer;
  }
  return text;
}

void PrintSummary(const kinematics::Model& model) {
  std::printf("model: %s (%s)\n", model.name().c_str(), model.source().c_str());
  std::printf("dofs: %d (6 base + %d joints)\n", model.num_dofs(), model.num_joints());
  for (int d = 0; d < model.num_dofs(); ++d) {
    std::printf("  %3d %s\n", d, model.dof_names()[d].c_str());
  }
  std::printf("joints: %d\n", model.num_joints());
  for (const kinematics::Joint& joint : model.joints()) {
    std::printf("  %-32s %-10s %s -> %s  axis (%.4g, %.4g, %.4g)  %s\n",
                joint.name.c_str(),
                kinematics::JointTypeName(joint.type),
                model.body(joint.parent_body).name.c_str(),
                model.body(joint.child_body).name.c_str(),
                joint.axis.x() + 0.0,  // no "-0"
                joint.axis.y() + 0.0,
                joint.axis.z() + 0.0,
                FormatLimits(joint.limits, joint.type).c_str());
  }
  std::vector<std::vector<int>> markers_of_body(model.num_bodies());
  for (int k = 0; k < model.num_markers(); ++k)
    markers_of_body[model.markers()[k].body].push_back(k);
  std::printf("bodies: %d\n", model.num_bodies());
  for (int b = 0; b < model.num_bodies(); ++b) {
    const kinematics::Body& body = model.body(b);
    std::printf("  %-32s parent %-24s depth %d  mass %.4g kg  markers %zu",
                body.name.c_str(),
                body.parent < 0 ? "(floating base)" : model.body(body.parent).name.c_str(),
                body.depth,
                body.mass,
                markers_of_body[b].size());
    if (!body.merged_links.empty()) {
      std::printf("  merged:");
      for (const std::string& link : body.merged_links) std::printf(" %s", link.c_str());
    }
    std::printf("\n");
  }
  std::printf("markers: %d\n", model.num_markers());
  for (int b = 0; b < model.num_bodies(); ++b) {
    if (markers_of_body[b].empty()) continue;
    std::printf("  %s:", model.body(b).name.c_str());
    for (int k : markers_of_body[b]) std::printf(" %s", model.markers()[k].name.c_str());
    std::printf("\n");
  }
  std::printf("chains: %zu\n", model.dof_chains().size());
  for (const std::vector<int>& chain : model.dof_chains()) {
    std::printf("  ");
    for (size_t i = 0; i < chain.size(); ++i) {
      std::printf("%s%s", i == 0 ? "" : " ", model.dof_names()[chain[i]].c_str());
    }
    std::printf("\n");
  }
  std::printf("tree depth: %d\n", model.tree_depth());
  if (model.has_mass()) {
    std::printf("total mass: %.4g kg\n", model.total_mass());
  } else {
    std::printf("total mass: not given\n");
  }
}

int PrintMarkerPositions(const kinematics::Model& model, const std::string& path) {
  if (model.num_markers() == 0) {
    return Fail(kName, "--q needs markers: give --markerset=FILE.csv (the model has none)");
  }
  io::CsvTable table;
  std::string error;
  if (!io::ReadCsv(path, &table, &error)) return Fail(kName, error);
  const int time_column = table.Column("time");
  if (time_column < 0) return Fail(kName, path + ": missing column 'time'");
  std::vector<int> column_of_dof(model.num_dofs(), -1);
  for (int c = 0; c < static_cast<int>(table.header.size()); ++c) {
    if (c == time_column) continue;
    const int dof = model.FindDof(table.header[c]);
    if (dof < 0) {
      return Fail(kName, path + ": column '" + table.header[c] + "' is not a DOF of the model");
    }
    if (column_of_dof[dof] >= 0) {
      return Fail(kName, path + ": duplicate column '" + table.header[c] + "'");
    }
    column_of_dof[dof] = c;
  }
  for (int d = 0; d < model.num_dofs(); ++d) {
    if (column_of_dof[d] < 0) {
      return Fail(kName, path + ": missing column '" + model.dof_names()[d] + "'");
    }
  }
  // Parse everything first so a bad row fails before any output.
  std::vector<double> times(table.rows.size());
  std::vector<Eigen::VectorXd> qs(table.rows.size(), Eigen::VectorXd(model.num_dofs()));
  for (size_t row = 0; row < table.rows.size(); ++row) {
    const std::vector<std::string>& fields = table.rows[row];
    if (!io::ParseDouble(fields[time_column], &times[row])) {
      return Fail(kName,
                  table.ErrorAt(static_cast<int>(row),
                                "bad number '" + fields[time_column] + "' in column 'time'"));
    }
    for (int d = 0; d < model.num_dofs(); ++d) {
      const std::string& text = fields[column_of_dof[d]];
      if (!io::ParseDouble(text, &qs[row][d])) {
        return Fail(
            kName,
            table.ErrorAt(static_cast<int>(row),
                          "bad number '" + text + "' in column '" + model.dof_names()[d] + "'"));
      }
    }
  }
  std::printf("time,marker,x,y,z\n");
  std::vector<Eigen::Vector3d> p_WM;
  for (size_t row = 0; row < qs.size(); ++row) {
    kinematics::MarkerPositions(model, qs[row], &p_WM);
    for (int k = 0; k < model.num_markers(); ++k) {
      std::printf("%.9g,%s,%.9g,%.9g,%.9g\n",
                  times[row],
                  model.markers()[k].name.c_str(),
                  p_WM[k].x(),
                  p_WM[k].y(),
                  p_WM[k].z());
    }
  }
  return 0;
}

int RunModel(const std::vector<std::string>& args) {
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  kinematics::Model model;
  std::string error;
  if (!LoadModelFromFlags(kName, /*require_markerset=*/false, &model, &error)) return Fail(kName, error);
  if (!FLAGS_q.empty()) return PrintMarkerPositions(model, FLAGS_q);
  PrintSummary(model);
  return 0;
}

}  // namespace

WAVEFIT_REGISTER_COMMAND(
    model,
    Command{"model",
            "Load a URDF model (and marker set), print a summary or marker positions",
            "--model=FILE.urdf [--markerset=FILE.csv] [--scale=S] "
            "[--link_scales=CSV] [--q=FILE.csv]",
            __FILE__,
            {"model", "markerset", "scale", "link_scales"},
            &RunModel});

}  // namespace wavefit::tools
