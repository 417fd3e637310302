// A small owning layer over libmatio for writing MAT v7.3 files (MAT v7.3 is HDF5: MATLAB's load,
// Octave, h5py and any HDF5 reader open it). Used by run_mat.h and design_mat.h.
//
// MATLAB is column-major: a variable of dims [r c] written from `colmajor` holds element (i, j) at
// colmajor[i + r j]; an HDF5 reader (h5py) sees the dims reversed ([c r], [N 6 6] for a 6 x 6 x N).
#pragma once

#include <complex>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

struct matvar_t;  // matio.h

namespace scantwin::io::mat {

// One MATLAB variable (or a field of a struct, an element of a cell), owned.
class Var {
 public:
  Var() = default;
  explicit Var(matvar_t* v) : v_(v) {}
  Var(Var&& o) noexcept : v_(std::exchange(o.v_, nullptr)) {}
  Var& operator=(Var&& o) noexcept;
  Var(const Var&) = delete;
  Var& operator=(const Var&) = delete;
  ~Var();
  matvar_t* get() const { return v_; }
  matvar_t* release() { return std::exchange(v_, nullptr); }

 private:
  matvar_t* v_ = nullptr;
};

// double array of `dims` (column-major data, prod(dims) values).
Var real(const std::string& name, const std::vector<std::size_t>& dims, const std::vector<double>& colmajor);
// a column vector n x 1
Var column(const std::string& name, const std::vector<double>& values);
Var scalar(const std::string& name, double value);
// complex double array (MATLAB's split storage: real and imaginary parts)
Var complex(const std::string& name, const std::vector<std::size_t>& dims,
            const std::vector<std::complex<double>>& colmajor);
Var logical(const std::string& name, bool value);
// char row vector (MATLAB char is UTF-16: non-ASCII bytes are written as '?')
Var text(const std::string& name, const std::string& value);
// cell array of char, n x 1 (MATLAB cellstr)
Var cellstr(const std::string& name, const std::vector<std::string>& values);
// cell array n x 1 of the given variables
Var cell(const std::string& name, std::vector<Var> elements);
// 1 x 1 struct; field names must be MATLAB identifiers (valid_name()), unique
Var structure(const std::string& name, std::vector<Var> fields);
// A JSON value as MATLAB data: object -> struct (keys made identifiers by valid_name()), array of
// numbers -> n x 1 double, array of strings -> cellstr, other arrays -> cell, string -> char,
// bool -> logical, number -> double, null -> [] (0 x 0 double).
Var from_json(const std::string& name, const nlohmann::json& value);

// `s` as a MATLAB identifier: letters, digits, '_' kept, anything else '_'; a leading digit or '_'
// gets a 'x' prefix; at most 63 characters.
std::string valid_name(const std::string& s);

// A MAT v7.3 file written to a temporary file beside `path` and renamed onto it by commit(): a run
// that fails half-way never leaves a partial file at `path`. Throws std::runtime_error naming the path.
class Writer {
 public:
  explicit Writer(std::string path);
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  ~Writer();  // removes the temporary file if not committed
  void write(Var v);
  void commit();

 private:
  std::string path_, tmp_;
  void* mat_ = nullptr;  // mat_t*
  bool committed_ = false;
};

}  // namespace scantwin::io::mat
