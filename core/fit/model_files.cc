#include "core/fit/model_files.h"

#include "core/io/atomic_file.h"
#include "core/io/read_file.h"
#include "core/io/link_scales_table.h"
#include "core/io/marker_set_table.h"
#include "kinematics/marker_set.h"
#include "kinematics/model_writer.h"
#include "kinematics/scaling.h"

namespace wavefit::core {
namespace {

// "PATH:LINE: MESSAGE", as the readers word their own errors.
std::string At(const std::string& path, int line, const std::string& message) {
  return path + ":" + std::to_string(line) + ": " + message;
}

}  // namespace

bool LoadModel(const ModelFiles& files,
               kinematics::Model* model,
               std::vector<std::string>* warnings,
               std::string* error,
               std::vector<std::string>* links_only,
               std::map<std::string, double>* stiffness) {
  if (files.urdf.empty()) {
    *error = "urdf: no file given";
    return false;
  }
  if (!kinematics::LoadUrdf(files.urdf, files.urdf_options, model, error, warnings)) return false;
  if (!ApplyScalesFromFile(files.scale, files.link_scales, model, error)) return false;
  return files.markerset.empty() || LoadMarkerSet(files.markerset, model, error, links_only, stiffness);
}

bool ApplyScalesFromFile(double uniform_scale,
                         const std::string& link_scales_csv,
                         kinematics::Model* model,
                         std::string* error) {
  std::vector<io::LinkScaleRow> rows;
  if (!link_scales_csv.empty() && !io::ReadLinkScalesTable(link_scales_csv, &rows, error)) {
    return false;
  }
  std::vector<kinematics::LinkScale> link_scales;
  for (const io::LinkScaleRow& row : rows) link_scales.push_back({row.link, row.scale});
  int failed = -1;
  if (kinematics::ApplyScales(uniform_scale, link_scales, model, error, &failed)) return true;
  if (failed >= 0) *error = At(link_scales_csv, rows[failed].line, *error);
  return false;
}

bool LoadMarkerSet(const std::string& path,
                   kinematics::Model* model,
                   std::string* error,
                   std::vector<std::string>* links_only,
                   std::map<std::string, double>* stiffness) {
  std::vector<io::MarkerSetRow> rows;
  if (!io::ReadMarkerSetTable(path, &rows, error)) return false;
  std::vector<kinematics::MarkerSpec> markers;
  std::vector<std::string> estimated;
  for (const io::MarkerSetRow& row : rows) {
    if (!row.p_LM.has_value()) {
      if (links_only == nullptr) {
        *error = At(path, row.line,
                    "offset missing for marker '" + row.marker +
                        "' (x, y, z empty; estimate it with wavefit markerset or fit --calibrate)");
        return false;
      }
      estimated.push_back(row.marker);
    }
    kinematics::MarkerSpec spec;
    spec.name = row.marker;
    spec.link = row.link;
    spec.p_LM = row.p_LM.value_or(Eigen::Vector3d::Zero());
    spec.weight = row.weight;
    markers.push_back(std::move(spec));
  }
  kinematics::Model result = *model;
  int failed = -1;
  if (!kinematics::AddMarkers(markers, &result, error, &failed)) {
    if (failed >= 0) *error = At(path, rows[failed].line, *error);
    return false;
  }
  if (!estimated.empty()) {
    // The URDF's inertial origins place a marker of unknown offset near the middle of its segment;
    // a model built from text (its source only a name) has the bones alone.
    std::string urdf_text, unread;
    if (!result.source().empty() && !io::ReadFileBytes(result.source(), &urdf_text, &unread)) urdf_text.clear();
    const std::vector<Eigen::Vector3d> centres = kinematics::SegmentCentres(result, urdf_text);
    std::vector<Eigen::Vector3d> p_BM;
    for (const kinematics::Marker& marker : result.markers()) p_BM.push_back(marker.p_BM);
    for (const std::string& name : estimated) {
      const int j = result.FindMarker(name);
      p_BM[j] = centres[result.markers()[j].body];
    }
    if (!kinematics::SetMarkerOffsets(p_BM, &result, error)) return false;
    links_only->insert(links_only->end(), estimated.begin(), estimated.end());
  }
  if (stiffness != nullptr) {
    for (const io::MarkerSetRow& row : rows) {
      if (row.stiffness.has_value()) (*stiffness)[row.marker] = *row.stiffness;
    }
  }
  *model = std::move(result);
  return true;
}

bool WriteScaledUrdf(const kinematics::Model& model, const std::string& path, std::string* error) {
  if (model.source().empty()) {
    *error = path + ": cannot write the URDF: the model was not loaded from a file";
    return false;
  }
  std::string source_text;
  if (!io::ReadFileBytes(model.source(), &source_text, error)) return false;
  std::string urdf_text;
  if (!kinematics::ScaledUrdfText(model, source_text, &urdf_text, error)) return false;
  return io::WriteFileAtomically(path, urdf_text, error);
}

bool WriteMarkerSet(const kinematics::Model& model,
                    const std::map<std::string, double>& stiffness,
                    const std::string& path,
                    const std::string& comment,
                    std::string* error) {
  return io::WriteFileAtomically(path, kinematics::MarkerSetCsvText(model, stiffness, comment), error);
}

}  // namespace wavefit::core
