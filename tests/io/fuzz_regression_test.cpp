// Inputs found by the fuzz harnesses (fuzz/, scripts/run-fuzzers.sh), kept as regression tests:
// each is read through the real reader and must give a clean one-line error naming the file.
// (Both below made ITK 5.2's teem NRRD reader leak when it refused them: reported by
// LeakSanitizer, suppressed as third-party in scripts/sanitizers/lsan.supp; our side must still
// turn them into a clean error.)
#include <gtest/gtest.h>

#include <string>

#include "io/read_test_util.h"
#include "labelmesh/io/read_label_image.h"

namespace labelmesh::io {
namespace {

struct FuzzCase {
  const char* name;  // harness and artifact hash prefix
  const char* ext;
  std::string bytes;
};

const FuzzCase kCases[] = {
    {"nrrd-leak-73b1bc790730", ".nrrd",
     std::string(
    "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: gzip\nspace: left-posterior"
    "-superior\nspace directions: (1.5,0,0) (0,1.5,0) (0,0,2.5)\nspace origin: (10,-20,30)\n\n"
    "\x1f\x8b\x08-t@\x00\x00\x00",
         177)},
    {"seg_nrrd-leak-52c64190a03d", ".seg.nrrd",
     std::string(
    "NRRD0004\ntype: uint8\ndimension: 4\nsizes: 2 4 4 4\nencoding: raw\nspace: left-posterio"
    "r-superior\nspace directions: none (1,0,0) (0,1,0) (0,0,1)\nkinds: list domain domain do"
    "main\nspace origin: (10,-20,30)\nSegment0_ID:=liver\nSegment0_Name:=liver\nSegment0_Colo"
    "r:=0.8 0.2 0.2\nSegment0_LabelValue:=1\nSegment0_Layer:=0\nSegment1_ID:=vessel\nSegment1"
    "_Name:=vessel\nSegment1_Color:=0.1 0.1 0.9\nSegment1_LabelValue:=1\nSegment1_Layer:=1\n\n"
    "\x00\x00\x01\x01\x00\x00\x01\x00\x01\x01\x00\x01\x01\x00\x00\x01\x01\x00\x01\x01\x00\x01"
    "\x00\x00\x01\x01\x00\x00\x01\x00\x01\x01\x00\x01\x01\x00\x01\x00\x00\x01\x01\x00\x01\x01"
    "\x00\x01\x00\x00\x01\x01\x00\x00\x01\x00\x01\x01\x00\x01\x01\x00\x01\x00\x00\x01\x01\x00"
    "\x00\x01\x00\x01\x01\x00\x01\x01\x00\x01\x00\x00\x01\x01\x00\x00\x01\x00\x01\x01\x00\x01"
    "\x01\x00\x01\x00\x00\x01\x01\x00\x00\x01\x00\x01\x01\x00\x01\x01\x00",
         526)},
};

TEST(FuzzRegression, FoundInputsGiveACleanError) {
  testing::TempDir dir;
  for (const auto& c : kCases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.file(std::string("input") + c.ext);
    testing::write_bytes(path, c.bytes);
    auto img = read_label_image(path);
    ASSERT_FALSE(img.ok()) << "accepted";
    EXPECT_EQ(img.status().code(), StatusCode::kIoError) << img.status().message();
    EXPECT_EQ(img.status().message().rfind(path + ": ", 0), 0u) << img.status().message();
    EXPECT_EQ(img.status().message().find('\n'), std::string::npos) << img.status().message();
  }
}

}  // namespace
}  // namespace labelmesh::io
