#include "tools/replay/motion.h"

#include <cmath>

#include "core/io/npz_reader.h"

namespace wavefit::replay {
namespace {

std::string ShapeText(const std::vector<std::int64_t>& shape) {
  std::string text = "(";
  for (size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + (shape.size() == 1 ? ",)" : ")");
}

// The named array with `rank` dimensions, the last one `last` when positive.
bool GetArray(const std::vector<io::NpyArray>& arrays,
              const std::string& name,
              size_t rank,
              std::int64_t last,
              const io::NpyArray** array,
              std::string* error) {
  *array = io::FindNpyArray(arrays, name);
  if (*array == nullptr) {
    *error = "no '" + name + "' array";
    return false;
  }
  const std::vector<std::int64_t>& shape = (*array)->shape;
  if (shape.size() != rank || (last > 0 && shape.back() != last)) {
    *error = "'" + name + "' has shape " + ShapeText(shape) + ", expected " + std::to_string(rank) +
             " dimensions" + (last > 0 ? " ending in " + std::to_string(last) : "");
    return false;
  }
  return true;
}

// The values of a numeric array as a T x (product of the other extents) matrix, all finite.
bool ToMatrix(const io::NpyArray& array, Eigen::MatrixXd* matrix, std::string* error) {
  std::vector<double> values;
  if (!io::NpyToDoubles(array, &values, error)) return false;
  const std::int64_t rows = array.shape[0],
                     cols = rows > 0 ? static_cast<std::int64_t>(values.size()) / rows : 0;
  matrix->resize(rows, cols);
  for (std::int64_t r = 0; r < rows; ++r) {
    for (std::int64_t c = 0; c < cols; ++c) {
      const double v = values[r * cols + c];
      if (!std::isfinite(v)) {
        *error = "'" + array.name + "' holds " + (std::isnan(v) ? "NaN" : "an infinite value") +
                 " at frame " + std::to_string(r);
        return false;
      }
      (*matrix)(r, c) = v;
    }
  }
  return true;
}

bool ReadArrays(const std::vector<io::NpyArray>& arrays,
                Motion* motion,
                std::vector<std::string>* warnings,
                std::string* error) {
  const io::NpyArray *joint_pos, *joint_names, *body_pos, *body_quat, *body_names;
  if (!GetArray(arrays, "joint_pos", 2, 0, &joint_pos, error) ||
      !GetArray(arrays, "body_pos_w", 3, 3, &body_pos, error) ||
      !GetArray(arrays, "body_quat_w", 3, 4, &body_quat, error) ||
      !GetArray(arrays, "joint_names", 1, 0, &joint_names, error) ||
      !GetArray(arrays, "body_names", 1, 0, &body_names, error)) {
    return false;
  }
  const std::int64_t T = joint_pos->shape[0], J = joint_pos->shape[1], B = body_pos->shape[1];
  if (body_pos->shape[0] != T || body_quat->shape[0] != T) {
    *error = "frame counts differ: joint_pos has " + std::to_string(T) + ", body_pos_w " +
             std::to_string(body_pos->shape[0]) + ", body_quat_w " +
             std::to_string(body_quat->shape[0]);
    return false;
  }
  if (T == 0) {
    *error = "the motion has no frames";
    return false;
  }
  if (joint_names->shape[0] != J) {
    *error = "'joint_names' has " + std::to_string(joint_names->shape[0]) + " names for " +
             std::to_string(J) + " joint_pos columns";
    return false;
  }
  if (body_quat->shape[1] != B || body_names->shape[0] != B || B == 0) {
    *error = "body counts differ: body_pos_w has " + std::to_string(B) + ", body_quat_w " +
             std::to_string(body_quat->shape[1]) + ", body_names " +
             std::to_string(body_names->shape[0]);
    return false;
  }
  if (!io::NpyToStrings(*joint_names, &motion->joint_names, error) ||
      !io::NpyToStrings(*body_names, &motion->body_names, error) ||
      !ToMatrix(*joint_pos, &motion->joint_pos, error) ||
      !ToMatrix(*body_pos, &motion->body_pos, error) ||
      !ToMatrix(*body_quat, &motion->body_quat, error)) {
    return false;
  }
  motion->num_frames = static_cast<int>(T);
  motion->fps = 0;
  const io::NpyArray* fps = io::FindNpyArray(arrays, "fps");
  std::vector<double> fps_values;
  if (fps == nullptr) {
    warnings->push_back("no 'fps' array: times are not reported");
  } else if (!io::NpyToDoubles(*fps, &fps_values, error) || fps_values.size() != 1 ||
             !(fps_values[0] > 0) || !std::isfinite(fps_values[0])) {
    *error = "'fps' is not one positive number";
    return false;
  } else {
    motion->fps = fps_values[0];
  }
  return true;
}

}  // namespace

bool ReadMotion(const std::string& path,
                Motion* motion,
                std::vector<std::string>* warnings,
                std::string* error) {
  *motion = Motion();
  std::vector<io::NpyArray> arrays;
  if (!io::ReadNpz(path, &arrays, error)) return false;
  if (!ReadArrays(arrays, motion, warnings, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace wavefit::replay
