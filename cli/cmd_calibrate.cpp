// edgep4 calibrate fsr|scale|tremor: measured thresholds and scales for the geometry and
// tasks files. The analysis lives in lib/ (fsr_calibration, scale_calibration,
// tremor_calibration); this file parses options and writes the outputs.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "atomic_output.h"
#include "commands.h"
#include "error.h"
#include "fsr_calibration.h"
#include "geometry.h"
#include "geometry_update.h"
#include "scale_calibration.h"

namespace edgep4::cli {

namespace {

namespace fs = std::filesystem;

// With "--json -" stdout carries the JSON alone, so the summary moves to stderr.
std::ostream& summary_stream(const std::optional<fs::path>& json) {
  return json && *json == "-" ? std::cerr : std::cout;
}

// The JSON is staged before the geometry is touched and made visible last, so an error
// anywhere leaves neither a new JSON nor a changed geometry behind.
class JsonOutput {
 public:
  JsonOutput(const std::optional<fs::path>& path, const nlohmann::ordered_json& content)
      : path_(path), text_(content.dump(2) + "\n") {
    if (path_ && *path_ != "-") {
      pending_ = std::make_unique<PendingFile>(*path_);
      write_file_atomically(pending_->temp_path(), text_);
    }
  }
  void commit() {
    if (!path_) return;
    if (*path_ == "-") write_file_atomically("-", text_);
    else pending_->commit();
  }

 private:
  std::optional<fs::path> path_;
  std::string text_;
  std::unique_ptr<PendingFile> pending_;
};

struct FsrOptions {
  fs::path samples;
  std::optional<fs::path> gripped;
  std::optional<fs::path> update;
  std::optional<fs::path> json;
  FsrCalibrationParams params;
};

int run_fsr(const FsrOptions& o) {
  std::optional<Geometry> geometry;
  if (o.update) geometry = load_geometry(*o.update);
  const FsrRecording recording = load_fsr_recording(o.samples, o.gripped, o.params.adc_bits);
  if (geometry && geometry->cells() != recording.cells)
    throw InputError(fmt::format("{}: rows x columns = {} x {} = {} cells, but {} has {} FSR columns (f0 .. f{})",
                                 o.update->string(), geometry->rows, geometry->columns, geometry->cells(),
                                 o.samples.string(), recording.cells, recording.cells - 1));
  const FsrCalibration result = calibrate_fsr(recording, o.params);
  summary_stream(o.json) << fsr_calibration_summary(recording, result);
  if (!result.threshold) throw InputError(fmt::format("{}: no FSR threshold: {}", o.samples.string(), result.refusal));

  JsonOutput json(o.json, fsr_calibration_to_json(recording, result));
  if (o.update) {
    const unsigned before = geometry->fsr_threshold;
    update_geometry_file(*o.update, {{{"fsr_threshold"}, *result.threshold}});
    summary_stream(o.json) << fmt::format("Updated {}: fsr_threshold {} -> {}\n", o.update->string(), before,
                                          *result.threshold);
  }
  json.commit();
  return 0;
}

void add_fsr(CLI::App& calibrate, Runner& run) {
  auto o = std::make_shared<FsrOptions>();
  auto* cmd = calibrate.add_subcommand("fsr", "FSR threshold from released/gripped recordings of the array");
  cmd->add_option("--samples", o->samples,
                  "CSV: time column, f0..f(N-1), and a 'phase' column (released/gripped) unless --gripped is given")
      ->required();
  cmd->add_option("--gripped", o->gripped, "CSV of the gripped phase; --samples then holds the released phase");
  cmd->add_option("--update", o->update, "geometry file whose fsr_threshold is replaced (atomically)");
  cmd->add_option("--json", o->json, "write the numbers as JSON (- for stdout)");
  cmd->add_option("--margin-sigmas", o->params.k, "required margin on each side, in noise standard deviations")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--min-response", o->params.min_response,
                  "counts the gripped mean must rise above the released mean, else the cell is dead")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 65535.0));
  cmd->add_option("--per-cell-spread", o->params.per_cell_spread,
                  "per-cell thresholds differing by more than this many counts are recommended")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 65535.0));
  cmd->add_option("--adc-bits", o->params.adc_bits, "ADC resolution (the paper's Arduino: 10)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  cmd->callback([o, &run] { run = [o] { return run_fsr(*o); }; });
}

struct ScaleOptions {
  ScaleRequirements req;
  std::optional<fs::path> update;
  std::optional<fs::path> json;
};

int run_scale(const ScaleOptions& o) {
  std::optional<Geometry> geometry;
  ScaleRequirements req = o.req;
  if (o.update) {
    geometry = load_geometry(*o.update);
    req.quaternion_units = geometry->scales.quaternion_units;  // --update changes only the position scale
  }
  const ScaleCalibration result = calibrate_scale(req);
  summary_stream(o.json) << scale_calibration_summary(result);
  if (!result.chosen) throw InputError(fmt::format("no position scale: {}", result.refusal));

  JsonOutput json(o.json, scale_calibration_to_json(result));
  if (o.update) {
    const double before = geometry->scales.position_units_per_mm;
    update_geometry_file(*o.update,
                         {{{"scales", "position_units_per_mm"}, json_number(result.chosen->position_units_per_mm)}});
    summary_stream(o.json) << fmt::format("Updated {}: scales.position_units_per_mm {:g} -> {:g}\n",
                                          o.update->string(), before, result.chosen->position_units_per_mm);
  }
  json.commit();
  return 0;
}

void add_scale(CLI::App& calibrate, Runner& run) {
  auto o = std::make_shared<ScaleOptions>();
  auto* cmd = calibrate.add_subcommand("scale", "fixed-point position multiplier from device ranges and resolutions");
  cmd->add_option("--workspace", o->req.workspace_mm, "operator device workspace: positions lie within +-MM")
      ->required()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--resolution-um", o->req.resolution_um, "operator device position resolution in um")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--robot-reach-mm", o->req.robot_reach_mm, "robot positions lie within +-MM (feedback travels too)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--robot-resolution-um", o->req.robot_resolution_um, "robot position resolution in um")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--quaternion-units", o->req.quaternion_units, "quaternion multiplier echoed into the snippet")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 32767.0));
  cmd->add_option("--min-exponent", o->req.min_exponent, "smallest power of ten tried")
      ->capture_default_str()
      ->check(CLI::Range(-6, 9));
  cmd->add_option("--max-exponent", o->req.max_exponent, "largest power of ten tried")
      ->capture_default_str()
      ->check(CLI::Range(-6, 9));
  cmd->add_option("--update", o->update, "geometry file whose scales.position_units_per_mm is replaced (atomically)");
  cmd->add_option("--json", o->json, "write the numbers as JSON (- for stdout)");
  cmd->callback([o, &run] {
    if (o->req.min_exponent > o->req.max_exponent)
      throw CLI::ValidationError("--min-exponent", "must not exceed --max-exponent");
    run = [o] { return run_scale(*o); };
  });
}

}  // namespace

void add_calibrate(CLI::App& app, Runner& run) {
  auto* calibrate = app.add_subcommand("calibrate", "measured FSR thresholds, fixed-point scales and tremor thresholds");
  calibrate->require_subcommand(1);
  add_fsr(*calibrate, run);
  add_scale(*calibrate, run);
}

}  // namespace edgep4::cli
