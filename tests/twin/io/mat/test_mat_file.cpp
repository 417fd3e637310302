// The MAT writer's own rules (names, atomic file, dims); the content is read back by independent
// readers (h5py) in tests/python/test_files.py.
#include <gtest/gtest.h>
#include <matio.h>

#include <filesystem>

#include "twin/io/mat/mat_file.h"

namespace mat = scantwin::io::mat;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("scantwin_test_mat_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(MatFile, ValidNamesAreMatlabIdentifiers) {
  EXPECT_EQ(mat::valid_name("P_x_x"), "P_x_x");
  EXPECT_EQ(mat::valid_name("with"), "with");
  EXPECT_EQ(mat::valid_name("3rd"), "x3rd");
  EXPECT_EQ(mat::valid_name("_a"), "x_a");
  EXPECT_EQ(mat::valid_name("a-b c"), "a_b_c");
  EXPECT_EQ(mat::valid_name(std::string(80, 'a')).size(), 63u);
}

TEST(MatFile, StructRejectsRepeatedFields) {
  std::vector<mat::Var> f;
  f.push_back(mat::scalar("a", 1.0));
  f.push_back(mat::scalar("a", 2.0));
  EXPECT_THROW(mat::structure("s", std::move(f)), std::invalid_argument);
}

TEST(MatFile, DimsMustMatchTheData) {
  EXPECT_THROW(mat::real("x", {2, 3}, {1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(mat::complex("z", {6, 6, 2}, std::vector<std::complex<double>>(71)), std::invalid_argument);
}

TEST(MatFile, UncommittedWriterLeavesNoFile) {
  const fs::path d = temp_dir("uncommitted");
  {
    mat::Writer w((d / "run.mat").string());
    w.write(mat::scalar("a", 1.0));
  }
  EXPECT_TRUE(fs::is_empty(d));
}

TEST(MatFile, UnwritableDirectoryThrowsNamingThePath) {
  try {
    mat::Writer w("/nonexistent_dir_scantwin/run.mat");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_scantwin/run.mat"), std::string::npos);
  }
}

TEST(MatFile, ComplexArrayIsColumnMajorV73) {
  const fs::path d = temp_dir("complex");
  const std::string path = (d / "z.mat").string();
  std::vector<std::complex<double>> v;
  for (int k = 0; k < 12; ++k) v.emplace_back(k, -0.5 * k);
  {
    mat::Writer w(path);
    w.write(mat::complex("Z", {2, 3, 2}, v));
    w.write(mat::from_json("j", nlohmann::json{{"a", 1.5}, {"b", {1, 2, 3}}, {"c", "txt"}}));
    w.commit();
  }
  mat_t* m = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(Mat_GetVersion(m), MAT_FT_MAT73);
  matvar_t* z = Mat_VarRead(m, "Z");
  ASSERT_NE(z, nullptr);
  ASSERT_EQ(z->rank, 3);
  EXPECT_EQ(z->dims[0], 2u);
  EXPECT_EQ(z->dims[2], 2u);
  ASSERT_TRUE(z->isComplex);
  const auto* s = static_cast<mat_complex_split_t*>(z->data);
  // element (1, 2, 1) (0-based) is at 1 + 2 * 2 + 6 * 1 = 11
  EXPECT_EQ(static_cast<double*>(s->Re)[11], 11.0);
  EXPECT_EQ(static_cast<double*>(s->Im)[11], -5.5);
  Mat_VarFree(z);
  matvar_t* j = Mat_VarRead(m, "j");
  ASSERT_NE(j, nullptr);
  EXPECT_EQ(j->class_type, MAT_C_STRUCT);
  matvar_t* b = Mat_VarGetStructFieldByName(j, "b", 0);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->dims[0], 3u);
  EXPECT_EQ(static_cast<double*>(b->data)[2], 3.0);
  Mat_VarFree(j);
  Mat_Close(m);
}

}  // namespace
