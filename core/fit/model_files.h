#pragma once

// A performer or robot model from its files, and a (scaled, calibrated) model back to files:
// the URDF (kinematics/urdf_loader.h), a uniform scale and a per-link scale CSV
// (core/io/link_scales_table.h, kinematics/scaling.h), a marker-set CSV
// (core/io/marker_set_table.h, kinematics/marker_set.h). The readers check the text, the
// kinematics functions check the data against the model; errors of both name the file and line.

#include <map>
#include <string>
#include <vector>

#include "kinematics/model.h"
#include "kinematics/urdf_loader.h"

namespace wavefit::core {

/// The files (and the uniform scale) that describe a model, applied in this order.
struct ModelFiles {
  std::string urdf;  ///< Required.
  kinematics::UrdfOptions urdf_options;
  double scale = 1.0;       ///< Uniform scale, > 0 (kinematics::ApplyScales).
  std::string link_scales;  ///< Optional per-link scale CSV `link,scale`.
  std::string markerset;    ///< Optional marker-set CSV `marker,link,x,y,z[,weight][,stiffness]`.
};

/// Loads `files` into `*model` (replacing its contents): the URDF, then the scales, then the
/// marker set. Ignored URDF content goes to `warnings` (may be null), one line each naming the
/// file. @returns false with a one-line `error`: "urdf: no file given", "scale must be
/// positive, got X", or the error of LoadUrdf, ApplyScalesFromFile or LoadMarkerSet.
/// `links_only` and `stiffness` as for LoadMarkerSet.
bool LoadModel(const ModelFiles& files,
               kinematics::Model* model,
               std::vector<std::string>* warnings,
               std::string* error,
               std::vector<std::string>* links_only = nullptr,
               std::map<std::string, double>* stiffness = nullptr);

/// Sets the body scales from `uniform_scale` and the per-link scale CSV `link_scales_csv` (empty:
/// uniform only); see kinematics::ApplyScales. All or nothing.
/// @returns false with a one-line `error`: "scale must be positive, got X" or "PATH: ..." /
/// "PATH:LINE: ..." (unreadable, missing column, bad number, unknown or merged link, duplicate
/// link).
bool ApplyScalesFromFile(double uniform_scale,
                         const std::string& link_scales_csv,
                         kinematics::Model* model,
                         std::string* error);

/// Adds the markers of the marker-set CSV `path` to `*model` (after any already there); see
/// kinematics::AddMarkers. All or nothing.
/// @returns false with a one-line `error` "PATH: ..." (unreadable, missing header column) or
/// "PATH:LINE: ..." (unknown link, duplicate marker, bad number, missing value or offset,
/// negative weight or stiffness).
///
/// With `links_only` non-null, a row without an offset (x, y, z empty: only its link is known) is
/// accepted: the marker starts at its body's segment centre (kinematics::SegmentCentres, from the
/// model's URDF) and its name is appended to `*links_only`, for an estimate from data
/// (core/setup/marker_placement.h). Without it such a row is an error.
///
/// The `stiffness` column is a calibration setting, not part of the model: with `stiffness`
/// non-null, each marker with a value gets it there by name (CalibrationOptions::marker_stiffness;
/// a marker without one is not entered, the calibration's default applies). Left unchanged on error.
bool LoadMarkerSet(const std::string& path,
                   kinematics::Model* model,
                   std::string* error,
                   std::vector<std::string>* links_only = nullptr,
                   std::map<std::string, double>* stiffness = nullptr);

/// Writes kinematics::ScaledUrdfText of the file the model was loaded from (model.source()) to
/// `path`, atomically. @returns false with a one-line `error`: the model has no source file, the
/// source cannot be read or parsed, `path` cannot be written.
bool WriteScaledUrdf(const kinematics::Model& model, const std::string& path, std::string* error);

/// Writes kinematics::MarkerSetCsvText(model, stiffness, comment) to `path`, atomically.
/// @returns false with `error` naming `path` when it cannot be written.
bool WriteMarkerSet(const kinematics::Model& model,
                    const std::map<std::string, double>& stiffness,
                    const std::string& path,
                    const std::string& comment,
                    std::string* error);

}  // namespace wavefit::core
