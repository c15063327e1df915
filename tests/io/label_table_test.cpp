// Tests of read_label_table: ITK-SNAP, 3D Slicer (.ctbl, .csv) and FreeSurfer LUT files.
#include "labelmesh/io/label_table.h"

#include <gtest/gtest.h>

#include "read_test_util.h"

namespace labelmesh::io {
namespace {

using testing::TempDir;

StatusOr<LabelTable> table_from(const TempDir& dir, const std::string& name,
                                const std::string& text) {
  const std::string path = dir.file(name);
  testing::write_bytes(path, text);
  return read_label_table(path);
}

TEST(LabelTable, ItkSnapLabelDescriptionFile) {
  TempDir dir;
  const std::string text =
      "################################################\n"
      "# ITK-SnAP Label Description File\n"
      "# File format: \n"
      "# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL\n"
      "################################################\n"
      "    0     0    0    0        0  0  0    \"Clear Label\"\n"
      "    1   255    0    0        1  1  1    \"Liver\"\n"
      "    2     0  255    0     0.5  1  1    \"Portal vein (main branch)\"\n"
      "\n"
      " 1605     0    0  255        1  0  0    \"Tumor #1\"\n";
  auto t = table_from(dir, "snap.txt", text);
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->size(), 4u);
  EXPECT_EQ(t->at(0).name, "Clear Label");
  EXPECT_EQ(t->at(1).name, "Liver");
  EXPECT_DOUBLE_EQ(t->at(1).color[0], 1.0);
  EXPECT_DOUBLE_EQ(t->at(1).color[1], 0.0);
  EXPECT_EQ(t->at(2).name, "Portal vein (main branch)");
  EXPECT_DOUBLE_EQ(t->at(2).color[1], 1.0);
  EXPECT_EQ(t->at(1605).name, "Tumor #1");
  EXPECT_DOUBLE_EQ(t->at(1605).color[2], 1.0);
}

TEST(LabelTable, SlicerColorTable) {
  TempDir dir;
  const std::string text =
      "# Color table file /home/user/GenericAnatomyColors.ctbl\n"
      "# 3 values\n"
      "0 background 0 0 0 0\n"
      "1 tissue 128 174 128 255\n"
      "84 left_kidney 185 102 83 255\n";
  auto t = table_from(dir, "colors.ctbl", text);
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->size(), 3u);
  EXPECT_EQ(t->at(1).name, "tissue");
  EXPECT_NEAR(t->at(1).color[0], 128 / 255.0, 1e-12);
  EXPECT_NEAR(t->at(1).color[1], 174 / 255.0, 1e-12);
  EXPECT_EQ(t->at(84).name, "left_kidney");
  EXPECT_NEAR(t->at(84).color[2], 83 / 255.0, 1e-12);
}

TEST(LabelTable, SlicerCsvColorTable) {
  TempDir dir;
  const std::string text =
      "LabelValue,Name,Color_R,Color_G,Color_B,Color_A,Category\n"
      "0,background,0,0,0,0,\n"
      "7,\"Liver, left lobe\",221,130,101,255,anatomy\n";
  auto t = table_from(dir, "colors.csv", text);
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->size(), 2u);
  EXPECT_EQ(t->at(7).name, "Liver, left lobe");
  EXPECT_NEAR(t->at(7).color[0], 221 / 255.0, 1e-12);
}

TEST(LabelTable, FreeSurferLut) {
  TempDir dir;
  const std::string text =
      "#$Id: FreeSurferColorLUT.txt,v 1.105 2015/07/29 18:25:26 greve Exp $\n"
      "\n"
      "#No. Label Name:                            R   G   B   A\n"
      "\n"
      "0   Unknown                                 0   0   0   0\n"
      "1   Left-Cerebral-Exterior                  70  130 180 0\n"
      "2   Left-Cerebral-White-Matter              245 245 245 0\n"
      "   \n"
      "# Below is the color table for the cortical labels\n"
      "1035    ctx-lh-insula                       255 192 32  0\n";
  auto t = table_from(dir, "FreeSurferColorLUT.txt", text);
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->size(), 4u);
  EXPECT_EQ(t->at(1).name, "Left-Cerebral-Exterior");
  EXPECT_NEAR(t->at(1).color[1], 130 / 255.0, 1e-12);
  EXPECT_EQ(t->at(1035).name, "ctx-lh-insula");
  EXPECT_NEAR(t->at(1035).color[2], 32 / 255.0, 1e-12);
}

TEST(LabelTable, ThreeColourColumnsAndMultiWordNames) {
  TempDir dir;
  auto t = table_from(dir, "t.txt", "3 Right Kidney 10 20 30 255\n4 spleen 1 2 3\n");
  ASSERT_TRUE(t.ok()) << t.status().message();
  EXPECT_EQ(t->at(3).name, "Right Kidney");
  EXPECT_EQ(t->at(4).name, "spleen");
  EXPECT_NEAR(t->at(4).color[2], 3 / 255.0, 1e-12);
}

// The message names the file and line and holds `needle`.
void expect_error(const TempDir& dir, const std::string& text, int line,
                  const std::string& needle) {
  auto t = table_from(dir, "bad.txt", text);
  ASSERT_FALSE(t.ok()) << text;
  EXPECT_EQ(t.status().code(), StatusCode::kInvalidInput);
  const std::string prefix = dir.file("bad.txt") + ":" + std::to_string(line) + ": ";
  EXPECT_EQ(t.status().message().rfind(prefix, 0), 0u) << t.status().message();
  EXPECT_NE(t.status().message().find(needle), std::string::npos) << t.status().message();
}

TEST(LabelTable, BadLinesNameFileAndLine) {
  TempDir dir;
  expect_error(dir, "# header\n1 liver 1 2 3 255\n2 kidney 300 0 0 255\n", 3, "outside 0..255");
  expect_error(dir, "1 liver 1 2\n", 1, "expected 'index name R G B [A]'");
  expect_error(dir, "x liver 1 2 3 4\n", 1, "not an integer");
  expect_error(dir, "-4 liver 1 2 3 4\n", 1, "outside 0..2^31-1");
  expect_error(dir, "1 liver 1 2 3 255\n1 again 1 2 3 255\n", 2, "listed twice");
  expect_error(dir, "    1   255    0    0        1  1  1    \"Liver\n", 1, "unterminated");
  expect_error(dir, "    1   255    0    0   1  1    \"Liver\"\n", 1, "7 numbers");
  expect_error(dir, "    1   255    0    0   3  1  1    \"Liver\"\n", 1, "opacity");
  expect_error(dir, "LabelValue,Name,Color_R,Color_G,Color_B\n1,a,1,2\n", 2, "5 comma-separated");
}

TEST(LabelTable, MissingAndEmptyFiles) {
  TempDir dir;
  auto missing = read_label_table(dir.file("none.txt"));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kIoError);
  EXPECT_NE(missing.status().message().find(dir.file("none.txt")), std::string::npos);
  auto empty = table_from(dir, "empty.txt", "# only comments\n\n");
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("no label entries"), std::string::npos);
}

}  // namespace
}  // namespace labelmesh::io
