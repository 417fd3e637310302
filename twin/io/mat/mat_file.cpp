#include "twin/io/mat/mat_file.h"

#include <matio.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <unistd.h>

namespace scantwin::io::mat {

namespace {

std::vector<std::size_t> checked_dims(const std::vector<std::size_t>& dims, std::size_t values, const std::string& name) {
  std::size_t n = 1;
  for (auto d : dims) n *= d;
  if (dims.size() < 2 || n != values)
    throw std::invalid_argument("MAT variable '" + name + "': " + std::to_string(values) +
                                " values do not fill its dimensions");
  return dims;
}

Var make(const std::string& name, matio_classes cls, matio_types type, std::vector<std::size_t> dims,
         void* data, int flags) {
  matvar_t* v = Mat_VarCreate(name.c_str(), cls, type, static_cast<int>(dims.size()), dims.data(), data, flags);
  if (!v) throw std::runtime_error("libmatio could not create the variable '" + name + "'");
  return Var(v);
}

}  // namespace

Var& Var::operator=(Var&& o) noexcept {
  if (this != &o) {
    if (v_) Mat_VarFree(v_);
    v_ = std::exchange(o.v_, nullptr);
  }
  return *this;
}

Var::~Var() {
  if (v_) Mat_VarFree(v_);
}

Var real(const std::string& name, const std::vector<std::size_t>& dims, const std::vector<double>& colmajor) {
  auto d = checked_dims(dims, colmajor.size(), name);
  // Mat_VarCreate copies the data (no MAT_F_DONT_COPY_DATA); an empty array has no data at all.
  return make(name, MAT_C_DOUBLE, MAT_T_DOUBLE, d, colmajor.empty() ? nullptr : const_cast<double*>(colmajor.data()), 0);
}

Var column(const std::string& name, const std::vector<double>& values) { return real(name, {values.size(), 1}, values); }

Var scalar(const std::string& name, double value) { return real(name, {1, 1}, {value}); }

Var complex(const std::string& name, const std::vector<std::size_t>& dims,
            const std::vector<std::complex<double>>& colmajor) {
  auto d = checked_dims(dims, colmajor.size(), name);
  std::vector<double> re(colmajor.size()), im(colmajor.size());
  for (std::size_t i = 0; i < colmajor.size(); ++i) {
    re[i] = colmajor[i].real();
    im[i] = colmajor[i].imag();
  }
  mat_complex_split_t z{re.data(), im.data()};
  return make(name, MAT_C_DOUBLE, MAT_T_DOUBLE, d, &z, MAT_F_COMPLEX);
}

Var logical(const std::string& name, bool value) {
  unsigned char b = value ? 1 : 0;
  return make(name, MAT_C_UINT8, MAT_T_UINT8, {1, 1}, &b, MAT_F_LOGICAL);
}

Var text(const std::string& name, const std::string& value) {
  // MATLAB char is UTF-16; libmatio writes 8-bit data as one code unit per byte, so bytes above 127
  // (UTF-8 sequences) would become Latin-1 letters: say '?' instead of something wrong.
  std::string ascii = value;
  for (char& c : ascii)
    if (static_cast<unsigned char>(c) > 127) c = '?';
  return make(name, MAT_C_CHAR, MAT_T_UINT8, {1, ascii.size()}, ascii.empty() ? nullptr : ascii.data(), 0);
}

Var cell(const std::string& name, std::vector<Var> elements) {
  std::vector<matvar_t*> ptrs;
  for (auto& e : elements) ptrs.push_back(e.get());
  // Mat_VarCreate copies the pointer array; the cell then owns the elements (Mat_VarFree frees them).
  Var c = make(name, MAT_C_CELL, MAT_T_CELL, {ptrs.size(), 1}, ptrs.empty() ? nullptr : ptrs.data(), 0);
  for (auto& e : elements) e.release();
  return c;
}

Var cellstr(const std::string& name, const std::vector<std::string>& values) {
  std::vector<Var> e;
  for (const auto& v : values) e.push_back(text("", v));
  return cell(name, std::move(e));
}

Var structure(const std::string& name, std::vector<Var> fields) {
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const auto& f : fields) {
    names.emplace_back(f.get()->name ? f.get()->name : "");
    if (names.back().empty() || valid_name(names.back()) != names.back() || !seen.insert(names.back()).second)
      throw std::invalid_argument("MAT struct '" + name + "': bad or repeated field name '" + names.back() + "'");
  }
  std::vector<const char*> cnames;
  for (const auto& n : names) cnames.push_back(n.c_str());
  const std::size_t dims[2] = {1, 1};
  matvar_t* s = Mat_VarCreateStruct(name.c_str(), 2, const_cast<std::size_t*>(dims), cnames.data(),
                                    static_cast<unsigned>(cnames.size()));
  if (!s) throw std::runtime_error("libmatio could not create the struct '" + name + "'");
  Var out(s);
  for (auto& f : fields) {
    const std::string fname = f.get()->name;
    if (Mat_VarSetStructFieldByName(s, fname.c_str(), 0, f.get()) != nullptr)
      throw std::runtime_error("libmatio: struct '" + name + "' field '" + fname + "' was already set");
    f.release();  // owned by the struct now
  }
  return out;
}

std::string valid_name(const std::string& s) {
  std::string n;
  for (char c : s) n += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  if (n.empty() || !std::isalpha(static_cast<unsigned char>(n[0]))) n = "x" + n;
  if (n.size() > 63) n.resize(63);
  return n;
}

Var from_json(const std::string& name, const nlohmann::json& j) {
  if (j.is_object()) {
    std::vector<Var> fields;
    std::set<std::string> seen;
    for (const auto& [k, v] : j.items()) {
      std::string n = valid_name(k);
      for (int i = 2; !seen.insert(n).second; ++i) n = valid_name(k) + "_" + std::to_string(i);
      fields.push_back(from_json(n, v));
    }
    return structure(name, std::move(fields));
  }
  if (j.is_array()) {
    bool numbers = true, strings = true;
    for (const auto& e : j) {
      numbers = numbers && e.is_number();
      strings = strings && e.is_string();
    }
    if (numbers && !j.empty()) {
      std::vector<double> v;
      for (const auto& e : j) v.push_back(e.get<double>());
      return column(name, v);
    }
    if (strings && !j.empty()) return cellstr(name, j.get<std::vector<std::string>>());
    std::vector<Var> e;
    for (const auto& x : j) e.push_back(from_json("", x));
    return cell(name, std::move(e));
  }
  if (j.is_string()) return text(name, j.get<std::string>());
  if (j.is_boolean()) return logical(name, j.get<bool>());
  if (j.is_number()) return scalar(name, j.get<double>());
  return real(name, {0, 0}, {});
}

Writer::Writer(std::string path) : path_(std::move(path)) {
  const std::filesystem::path p(path_);
  tmp_ = (p.parent_path() / ("." + p.filename().string() + ".tmp" + std::to_string(::getpid()))).string();
  mat_ = Mat_CreateVer(tmp_.c_str(), "ScanTwin MAT v7.3 file (docs/data-formats.md)", MAT_FT_MAT73);
  if (!mat_) throw std::runtime_error(path_ + ": cannot create the MAT file");
}

Writer::~Writer() {
  if (mat_) Mat_Close(static_cast<mat_t*>(mat_));
  if (!committed_) std::remove(tmp_.c_str());
}

void Writer::write(Var v) {
  if (!mat_) throw std::logic_error("MAT writer already committed");
  if (Mat_VarWrite(static_cast<mat_t*>(mat_), v.get(), MAT_COMPRESSION_NONE) != 0)
    throw std::runtime_error(path_ + ": cannot write the MAT variable '" + std::string(v.get()->name) + "'");
}

void Writer::commit() {
  if (!mat_) throw std::logic_error("MAT writer already committed");
  const int rc = Mat_Close(static_cast<mat_t*>(mat_));
  mat_ = nullptr;
  if (rc != 0) throw std::runtime_error(path_ + ": cannot close the MAT file");
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw std::runtime_error(path_ + ": cannot move the MAT file into place: " + ec.message());
  committed_ = true;
}

}  // namespace scantwin::io::mat
