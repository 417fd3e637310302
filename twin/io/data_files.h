// Strict readers and writers of the offline data files of shared/spec/data-formats.md (v1):
//   plant.csv (PlantFrf), controller.csv (ControllerFrf), errors.csv (ScanRecord),
//   disturbance.csv (DisturbanceSpectrum), and the design result filter.json.
//
// Readers reject a bad file with io::DataError whose what() is ONE line "FILE:LINE: problem"
// (LINE is 1-based; 0 when the problem concerns the whole file, e.g. it cannot be opened).
// Writers emit `# key: value` metadata comments (with units), the header, and every number with
// %.17g (round-trips exactly). Writers throw std::invalid_argument for inconsistent data and
// std::runtime_error when the file cannot be written; they write to a temporary file in the same
// directory and rename it, so a failed write never leaves a partial file at `path`.
#pragma once

#include <istream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "twin/frequency_response.h"
#include "twin/peak_filter.h"
#include "twin/scan_record.h"

namespace scantwin::io {

const char* data_format_version();  // "v1"

// The one exception type of the readers. what() == "FILE:LINE: problem".
class DataError : public std::runtime_error {
 public:
  DataError(const std::string& file, std::size_t line, const std::string& problem);
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string problem_;
};

// `# key: value` comments before the header, in file order.
using Metadata = std::vector<std::pair<std::string, std::string>>;

// Relative tolerance for "same frequency points": twin/frequency_response.h kGridRelativeTolerance.
using scantwin::kGridRelativeTolerance;
// Relative tolerance on the sample period within a region of errors.csv (on top of the rounding of
// the printed time stamps: a file with 6 decimals may deviate by 1e-6 s per step).
inline constexpr double kSamplePeriodRelativeTolerance = 1e-6;

// A reference frequency grid to check a file against (e.g. the plant's), with its file name for messages.
struct GridCheck {
  const std::vector<double>* freq_hz = nullptr;
  std::string source = "plant.csv";
};

// Throws DataError(path, 0, "is a directory, not a file") when `path` names a directory (reading one
// would fail with a stream error that does not say why). Every file reader here calls it; so do the
// designer's readers of design.yaml and CBF.
void require_not_directory(const std::string& path);
// require_not_directory, and DataError(path, LINE, ...) at the first line holding a NUL byte (the text
// readers' tokens would end at it silently). For the readers that are not CsvReader-based (CBF).
void require_text_file(const std::string& path);
// DataError(name, LINE, ...) at the first line of `text` holding a NUL byte.
void require_text(const std::string& text, const std::string& name);

// Largest magnitude of a number in a CSV file: every quantity of these files (count, N, count/N, Hz,
// s) is far below it, and the design multiplies a few of them (a 1e308 entry overflows into inf/NaN).
inline constexpr double kMaxAbsDataValue = 1e30;
// Shortest sample period of errors.csv, s (1 GHz; a period of 5e-324 s is no measurement).
inline constexpr double kMinSamplePeriodS = 1e-9;

// Fewest samples a region of errors.csv may have. The symmetric Hann window of the spectra
// (designer/core/spectra.h) of N samples sums to (N - 1) / 2 but is 0 at both ends, so N = 2 gives an
// all-zero window (0/0 spectra) and N = 3 weights one sample only (a flat spectrum); its main lobe
// spans +-2 of the N/2 + 1 DFT bins, so N >= 8 keeps at least one bin above the lobe around DC.
inline constexpr std::size_t kMinRegionSamples = 8;
// Largest region id accepted (regions are numbered 1..R; the paper's stage has R = 4).
inline constexpr long kMaxRegionId = 1000000;

// ---- readers (from a file, or from a stream with a name used in messages) ----
PlantFrf read_plant_csv(const std::string& path, Metadata* metadata = nullptr);
PlantFrf parse_plant_csv(std::istream& in, const std::string& name, Metadata* metadata = nullptr);

ControllerFrf read_controller_csv(const std::string& path, const GridCheck& grid = {},
                                  Metadata* metadata = nullptr);
ControllerFrf parse_controller_csv(std::istream& in, const std::string& name, const GridCheck& grid = {},
                                   Metadata* metadata = nullptr);

ScanRecord read_errors_csv(const std::string& path, Metadata* metadata = nullptr);
ScanRecord parse_errors_csv(std::istream& in, const std::string& name, Metadata* metadata = nullptr);

DisturbanceSpectrum read_disturbance_csv(const std::string& path, const GridCheck& grid = {},
                                         Metadata* metadata = nullptr);
DisturbanceSpectrum parse_disturbance_csv(std::istream& in, const std::string& name,
                                          const GridCheck& grid = {}, Metadata* metadata = nullptr);

// ---- writers ----
// `extra` metadata is written after the built-in lines (format, content, units).
void write_plant_csv(const std::string& path, const PlantFrf& plant, const Metadata& extra = {});
void write_controller_csv(const std::string& path, const ControllerFrf& controller,
                          const Metadata& extra = {});
void write_errors_csv(const std::string& path, const ScanRecord& record, const Metadata& extra = {});
void write_disturbance_csv(const std::string& path, const DisturbanceSpectrum& spectrum,
                           const Metadata& extra = {});

// ---- design result filter.json ----
struct PredictedRms {
  double without = 0.0;  // eq. 29 without the filter (error units, e.g. count)
  double with = 0.0;     // with the designed filter
};

struct FilterResultFile {
  std::string axis = "x";
  PeakFilter filter;   // keys omega_rad_s, rho, eta
  double alpha = 0.0;  // 1 / disturbance unit
  bool feasible = false;
  std::map<std::string, PredictedRms> predicted_rms;  // per axis name; written only if non-empty
  nlohmann::json extra = nlohmann::json::object();    // further keys (iterations, margins, timings)
};

nlohmann::json to_json(const FilterResultFile& result);
// Strict: required keys axis, omega_rad_s, rho, eta, alpha, feasible; throws DataError(name, 0, ...).
// Checks the filter of eq. 1: omega_rad_s > 0, rho and eta in [0, 1], alpha >= 0, predictions finite.
FilterResultFile filter_result_from_json(const nlohmann::json& j, const std::string& name);
// The same, with the file's text to name the line of a bad key.
FilterResultFile filter_result_from_json(const nlohmann::json& j, const std::string& name, const std::string& text);
// Strict JSON: the whole text is one value (nothing after it), no duplicate key in any object, no NUL
// byte, numbers that fit a double. DataError(name, LINE, ...) otherwise.
nlohmann::json parse_json_text(const std::string& text, const std::string& name);
void write_filter_json(const std::string& path, const FilterResultFile& result);
FilterResultFile read_filter_json(const std::string& path);

// Writes `content` to `path` atomically (temporary file in the same directory + rename).
// Throws std::runtime_error naming the path on failure.
void write_file_atomically(const std::string& path, const std::string& content);

// Several output files that appear together or not at all (e.g. filter.json and its HTML report):
// stage() writes each one to a temporary file beside its path (throws std::runtime_error naming the
// path, nothing renamed yet); commit() renames them all into place; whatever was not committed is
// removed by the destructor.
class StagedFiles {
 public:
  StagedFiles() = default;
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;
  ~StagedFiles();
  void stage(const std::string& path, const std::string& content);
  void commit();

 private:
  std::vector<std::pair<std::string, std::string>> staged_;  // (temporary, final path)
};

}  // namespace scantwin::io
