#include "kinematics/marker_set.h"

#include "core/io/csv.h"
#include "kinematics/internal/model_access.h"

namespace wavefit::kinematics {

bool LoadMarkerSet(const std::string& path, Model* model, std::string* error) {
  io::CsvTable table;
  if (!io::ReadCsv(path, &table, error)) return false;
  const char* kRequired[] = {"marker", "link", "x", "y", "z"};
  int column[5];
  for (int c = 0; c < 5; ++c) {
    column[c] = table.Column(kRequired[c]);
    if (column[c] < 0) {
      *error = path + ": missing column '" + kRequired[c] +
               "' (header must be marker,link,x,y,z[,weight])";
      return false;
    }
  }
  const int weight_column = table.Column("weight");
  const int stiffness_column = table.Column("stiffness");
  Model result = *model;
  for (int row = 0; row < static_cast<int>(table.rows.size()); ++row) {
    const std::vector<std::string>& fields = table.rows[row];
    for (int c = 0; c < 5; ++c) {
      if (fields[column[c]].empty()) {
        *error = table.ErrorAt(row, std::string("missing value in column '") + kRequired[c] + "'");
        return false;
      }
    }
    const std::string& name = fields[column[0]];
    const std::string& link = fields[column[1]];
    Eigen::Vector3d p_LM;
    for (int a = 0; a < 3; ++a) {
      if (!io::ParseDouble(fields[column[2 + a]], &p_LM[a])) {
        *error = table.ErrorAt(row,
                               std::string("bad number '") + fields[column[2 + a]] +
                                   "' in column '" + kRequired[2 + a] + "'");
        return false;
      }
    }
    double weight = 1.0;
    if (weight_column >= 0 && !fields[weight_column].empty()) {
      if (!io::ParseDouble(fields[weight_column], &weight)) {
        *error =
            table.ErrorAt(row, "bad number '" + fields[weight_column] + "' in column 'weight'");
        return false;
      }
      if (weight < 0) {
        *error = table.ErrorAt(row, "negative weight " + fields[weight_column]);
        return false;
      }
    }
    double stiffness = -1.0;
    if (stiffness_column >= 0 && !fields[stiffness_column].empty()) {
      if (!io::ParseDouble(fields[stiffness_column], &stiffness)) {
        *error = table.ErrorAt(
            row, "bad number '" + fields[stiffness_column] + "' in column 'stiffness'");
        return false;
      }
      if (stiffness < 0) {
        *error = table.ErrorAt(row, "negative stiffness " + fields[stiffness_column]);
        return false;
      }
    }
    if (result.FindLink(link) == nullptr) {
      *error = table.ErrorAt(row, "unknown link '" + link + "' for marker '" + name + "'");
      return false;
    }
    if (result.FindMarker(name) >= 0) {
      *error = table.ErrorAt(row, "duplicate marker '" + name + "'");
      return false;
    }
    std::string add_error;
    if (!AddMarker(name, link, p_LM, weight, &result, &add_error)) {
      *error = table.ErrorAt(row, add_error);
      return false;
    }
    internal::ModelAccess::markers(&result).back().stiffness = stiffness;
  }
  *model = std::move(result);
  return true;
}

}  // namespace wavefit::kinematics
