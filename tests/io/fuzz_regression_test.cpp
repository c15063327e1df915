// Inputs found by the fuzz harnesses (fuzz/, scripts/run-fuzzers.sh), kept as regression tests:
// each is read through the real reader and must give a clean one-line error naming the file.
// (The NIfTI case aborted the whole process inside ITK; read_label_image now refuses its NaN
// sform before ITK sees it. The two NRRD cases made ITK 5.2's teem NRRD reader leak when it
// refused them, and the MetaImage case, whose ElementDataFile names no file, made MetaIO's MetaImage::ReadStream leak
// the std::ifstream it opened for it: reported by LeakSanitizer, suppressed as third-party in
// scripts/sanitizers/lsan.supp; our side must still turn them into a clean error.)
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "io/read_test_util.h"
#include "labelmesh/io/read_label_image.h"

namespace labelmesh::io {
namespace {

struct FuzzCase {
  const char* name;  // harness and artifact hash prefix
  const char* ext;
  std::string bytes;
  StatusCode code = StatusCode::kIoError;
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
    {"metaimage-leak-b45f83bfe105", ".mha",
     std::string(
    "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOet = 1 2 3\nElementSpac"
    "ing = 0.5 0.5 1.2\nDimSize = 4 4 4\nElementType = MET_SHORT\nElementDataFile = LOCset = "
    "1 2 3\nElementSpacing = 0.5 0.5 1.2\nDimSize =Color 4 4 4\nElementType = MET_UCHAR\nElem"
    "entDataFile = LOCAL\nx\x9c""c`bfdb`\x04\x92\x0c@\x06""3\x03\xa9\\\x00\x0c\xf9\x00g",
         296)},
    // NaN in the sform (sform_code 4): ITK 5.2's NiftiImageIO aborted the process in vnl_svd.
    {"nifti-crash-91bf278aea9d", ".nii",
     std::string(
    "\\\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x03\x00\x04\x00"
    "\x04\x00\x04\x00\x01\x00\x01\x00\x01\x00\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x02\x00\x08\x00\x00\x00\x00\x00\x80?\x00\x00\x00@\x00\x00\x00@\x00\x00"
    "\x00@\x00\x00\x80?\x00\x00\x80?\x00\x00\x80?\x00\x00\x80?\x00\x00\xb0""C\x00\x00\x80?"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x01\x00\x04\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\xa0\xc1\x00\x00\xf0\xc1\x00\x00 \xc1\x00\x00\x00\xc0\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\xb4""B\x00\x00\x00\x00\x00\x00\x00@\x00\x00\x00\x00\x00\x00\xfc\xc2\xff\xff\xff"
    "\xff\xff\xff\xff,\x00\x00\x00@\x00\x00\x90\xc2\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00n+1\x00\x00\x00\x00\x00\x00\x02\x03\x01\x02\x00\x01\x02\x03\x01"
    "\x00\x03\x01\x02\x03\x00\x02\x03\x01\x02\x00\x01\x02\x03\x01\x00\x03\x01\x02\x03\x00\x02"
    "\x03\x01\x02\x00\x01\x02\x03\x01\x00\x03\x01\x02\x03\x00\x02\x03\x01\x02\x00\x01\x02\x03"
    "\x01\x00\x03\x01\x02\x03\x00\x02\x03\x01",
         416),
     StatusCode::kInvalidInput},
    // An RGB24 image (big-endian, 1 voxel) with scl_slope -25443 and the magic "n+2" in a
    // 348-byte header: ITK 5.2 took it for float components and copied 12 bytes out of a 4-byte
    // buffer (a heap overflow in NiftiImageIO::Read; found by the CI fuzz run).
    {"nifti-crash-2771e33d31d3", ".nii",
     std::string(
    "\x5c\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x03\x00\x04\x00\x04\x00\x04\x00\x01\x00\x01"
    "\x00\x01\x00\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x02\x00\x08"
    "\x00\x00\x00\x00\x00\x80\xbf\x00\x00\x00@\x00\x00\x00@\x00\x00\x00@\x00\x00\x80\x3f\x00"
    "\x00\x80\x3f\x00\x00\x80\xaf\xaf\xaf\xaf\xaf\xaf\xaf\xaf\xaf\xaf\xaf\xaf\xc6\xc6\xc6\xc6"
    "\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6"
    "\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6"
    "\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6"
    "\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6"
    "\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\xc6\x00\x00\x00\x00.mhd\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x03\x00\x04\x00\x04\x00"
    "\x04\x00\x01\x00\x01\x00\x01\x00\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x02\x00\x08\x00\x00\x00\x00\x00\x80\xbf\x00\x00\x00@\x00\x00\x00@\x00\x00\x00"
    "@\x00\x00\x80\x3f\x00\x00\x80\x3f\x00\x00\x3f\x00\x00\x80\x3f\x00\x00\x80\xaf\xaf\xaf"
    "\xaf\xaf\xaf\xaf\xaf\xaf\xaf\x00\x00@\x00\x00\x90\xc2\x00\x00\x00\x00\x00\xff\xff\xff"
    "\xf7\x00\x00\x00\x00\x00\x00\x00n+2\x00\x00\x00\x00\x00\x00\x02\x03\x09\x02\x01",
         358),
     StatusCode::kInvalidInput},
    // 352 bytes whose size field says NIfTI-2 (540) but which hold only a NIfTI-1 header, with
    // the magic "n+2" at 344 and a non-finite transform: nifti_io reads its first 348 bytes as
    // NIfTI-1 (dim[0] decides the byte order), where vnl_svd aborted on the matrix; our
    // header check had taken it for no NIfTI at all (found by fuzz_nifti with -seed=2).
    {"nifti-crash-49b220142aaa", ".nii",
     std::string(
    "\x1c\x02\x00\x00n+2\x00\x0d\x0a\x1a\x0a\x02\x00\x08\x00\x03\x00\x00\x00\x00\x00\x00\x00"
    "\x04\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x03\x00\xfd\x00\x01\x00\x04\x00\x01"
    "\x00\x01\x00\x01\x00\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x08"
    "\x00\x00\x00\x02\x00\x00\x00\x80\xbf\x00\x00\x00@\x00\x00\x00@\x00\x00\x00@\x00\x00\x80"
    "\x3f\x00\x00\x80\x3f\x00\x00\x80\x3f\x00\x00\x80\x3f\x00\x00\xb0""C\x10\x00\x80\x3f\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x03\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\xf6\xff\xff\xff\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x80\xbf\x00\x00\x00@\x00\x00\x00@\x00\x00\x00@\x00\x00\x80\x3f\x00\x00"
    "\x80\x3f\x00\x00\x80\x3f\x00\x00\x80\x3f\x00\x00\xb0""C\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x80\x3f\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x1f\x8b\x08\x00\xed\x04\x22k\x02\xff\x8b""ad \x0a""0\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x00\xff\xff\xff\xff\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\xff\x00\x00\x00"
    "\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00"
    "\x1c\x02\x00\x00\x00\x00n+2\x00R\xc0\x00\x00",
         352),
     StatusCode::kInvalidInput},
    {"metaimage-crash-ff30e54c75b4", ".mha",
     std::string(
    "ObjectType = Image\nNDims = 1\nBinaryData = TruT=e amge\nNtT:4=88\x01""88\nNe\nBinaryD"
    "ataByteOrderMSB = False\nCompressedData = True\nCompresessedDataSize sedDataSize = Obj"
    "ectType = Image\nNDims Obj\x00mtT:=88888888888888ype = 8Image\nN8entSpacing = 0.5 0.5 "
    "1.2\nDimSize = 4 4 4\nElementType = MET_UCHAR\nElementDataFile = ",
         303),
     StatusCode::kInvalidInput},
    {"metaimage-oom-905391349133", ".mha",
     std::string(
    "objeCtT888888888888888888888\xe9""88888888888888888888 3\nBinaryDat8\xe9""888888888888"
    "87777776 3\nBinaryData = True\nBinaryDataByteOrderMSB1=DICMtET_UCHAR\n4 0 4\nElementTy"
    "pe = MET_UCHAR\nE\xff\xff\xff\xff\xff\xff\xff\x00taFile =alVVVVVVVVVVVVVVVVVVVVVVVVVVV"
    "VVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVVL\nx\x9c""c`bfdb`\x04\x92\x0c@\x03\xa9"
    "\\\x00\x0c\xf9\x00g",
         289),
     StatusCode::kInvalidInput},
    {"metaimage-timeout-3a0cdb52df2c", ".mha",
     std::string(
    "ObjectType = Image\nNDims\x00=88888888888888888888888888888\x00\x00\x00\x00\x00\x00\x00"
    "\x00\x00\x00\x00\x00""8888888888888888888888888888888888888888888888888 3\nBi2aryData "
    "= True\nBinararyDataByteOrderMSB = False\nCompressedset = 1 2 3\nElementSpacing = 0.5 "
    "0.5 1.2\nDimSize = 4 0 4lementType = MET_UCHAR\nElementDataFile = LOCAL\nx\x9c""c\x04""d"
    "bOb\x92`fj`b\x0c@",
         299),
     StatusCode::kInvalidInput},
    {"metaimage-crash-40fe366bacba", ".mha",
     std::string(
    "O\xc8\xc8\xc8\xc8\xc8NDims\xc8\xc8\xc8\xc8\xc8\xc8\xc8\xc8""bjectT\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d\x1d"
    "\x1d\x1d\x1dype = #I",
         261),
     StatusCode::kInvalidInput},
    {"metaimage-leak-d5f13acc973e", ".mha",
     std::string(
    "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\nComp"
    "ressedData = True\nCompressedDataSize = 23\nT\x8e\x9e\x91\x8c\x99\x90\x8d\x9cMatrix = "
    "1 0 0 0 1 0 0 0 1\nOffset = 1 2 3\nElementSpacing = 0.5 0.5 1.2\nDimSize = 4 4 4\nElem"
    "entType = MET_UCHAR\nElementDataFile = LOCAL\x90%\x01\x00\xd0`\x00\x00""b`\x04\x92\x0c"
    "@\x06""1\x03\xa9\\\x00\x0c\xf9\x00g",
         291),
     StatusCode::kInvalidInput},  // its ElementDataFile "LOCAL\x90%..." is a malformed pattern
    {"metaimage-crash-d167dec9d5a3", ".mha",
     std::string(
    "\xff\xff\xff\xff\xff\xff\xff\xff\xffObjectType = Image\nNDims = 3\nB = 1 0 0 0 ing = 0"
    ".5 0.5 1.2\nDimSize = 4 4 4\nElementType = MET_SHORT\nElementDataFile = L{{{{{{{{{{{{{"
    "{{{{{%{{{{{{{{{{{{{\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a"
    "\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a"
    "\x8a\x8a\x8a\x83\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a"
    "\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8auE\nBOCAL\nx\x9c""c```b`f`\x04\x92\x0c"
    "`\x12\xc4""f\x80\x8a""00\xd0\\\x16\x00\x19\x8c\x00g",
         270),
     StatusCode::kInvalidInput},
    {"metaimage-crash-578faa696262", ".mha",
     std::string(
    "\xff\xff\xff\xff\xff\xff\xff\xff\xffObjectType = Image\nNDims = 3\nB = 1 0 0 0 ing = 0"
    ".5 0.5 1.2\nDimSize = 4 4 4\nElementType = MET_SHORT\nElementDataFile = L{{{{{{{{{{{{{"
    "{{{{{%{{{{{{{{{{{{{\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a"
    "\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8a\x8aims = 3\nB = 1 0 0"
    " 0 ing = 0.5 0.5 1.2\nDimSize = 4 4 4\nEleme`b`f`\x04\x92\x0c`\x12\xc4""f\x80\x8a""00\xd0"
    "\\\x16\x00\x19\x8c\x00g",
         276),
     StatusCode::kInvalidInput},
};

// Reads `bytes` as a file of extension `ext`: it must be refused with `code`, a one-line message
// naming the file (and `mention`, when given).
void expect_clean_error(const char* ext, const std::string& bytes, StatusCode code,
                        const char* mention = nullptr) {
  testing::TempDir dir;
  const std::string path = dir.file(std::string("input") + ext);
  testing::write_bytes(path, bytes);
  auto img = read_label_image(path);
  ASSERT_FALSE(img.ok()) << "accepted";
  EXPECT_EQ(img.status().code(), code) << img.status().message();
  EXPECT_EQ(img.status().message().rfind(path + ": ", 0), 0u) << img.status().message();
  EXPECT_EQ(img.status().message().find('\n'), std::string::npos) << img.status().message();
  if (mention) EXPECT_NE(img.status().message().find(mention), std::string::npos) << img.status().message();
}

std::string nan_sform_nifti() {
  for (const auto& c : kCases)
    if (std::string(c.name) == "nifti-crash-91bf278aea9d") return c.bytes;
  return {};
}

// nifti-crash-2e9ae0b3199f: the case above with the magic "n+2" in its 348-byte header (nifti_io
// still reads it as NIfTI-1) and one more sform byte changed; ITK aborted the same way.
TEST(FuzzRegression, NiftiWithAnOddMagicAndANanSformGivesACleanError) {
  std::string bytes = nan_sform_nifti();
  ASSERT_EQ(bytes.size(), 416u);
  bytes[299] = '\x25';
  bytes[346] = '2';
  expect_clean_error(".nii", bytes, StatusCode::kInvalidInput, "sform");
}

// nifti-crash-31672c4be3d7 (found by the fixed-seed fuzz run on a fresh clone): the same case
// with its size field corrupted (0x0100015c, neither 348 nor 540 in either byte order); nifti_io
// still reads it by its magic and dim[0], and ITK aborted the same way.
TEST(FuzzRegression, NiftiWithACorruptSizeFieldAndANanSformGivesACleanError) {
  std::string bytes = nan_sform_nifti();
  ASSERT_EQ(bytes.size(), 416u);
  bytes[3] = '\x01';
  expect_clean_error(".nii", bytes, StatusCode::kInvalidInput, "sform");
}

// A well-formed NIfTI-1 RGB24 image of 4x4x4 voxels, little-endian, scaled by `slope`.
std::string rgb_nifti(float slope) {
  std::string b(352 + 4 * 4 * 4 * 3, '\0');
  const auto put16 = [&](std::size_t at, std::int16_t v) { std::memcpy(&b[at], &v, 2); };
  const auto put32 = [&](std::size_t at, std::int32_t v) { std::memcpy(&b[at], &v, 4); };
  const auto putf = [&](std::size_t at, float v) { std::memcpy(&b[at], &v, 4); };
  put32(0, 348);
  const std::int16_t dim[8] = {3, 4, 4, 4, 1, 1, 1, 1};
  for (int d = 0; d < 8; ++d) put16(40 + 2 * d, dim[d]);
  put16(70, 128);  // DT_RGB24
  put16(72, 24);
  for (int d = 0; d < 8; ++d) putf(76 + 4 * d, 1.0f);
  putf(108, 352);  // vox_offset
  putf(112, slope);
  std::memcpy(&b[344], "n+1", 4);
  for (std::size_t i = 352; i < b.size(); ++i) b[i] = static_cast<char>(i % 3);
  return b;
}

// Whatever the scale, an RGB NIfTI is refused before ITK reads its voxels: with a scale ITK 5.2
// reads them as float components out of a buffer of bytes (nifti-crash-2771e33d31d3 above).
TEST(FuzzRegression, NiftiWithComponentsIsRefusedBeforeItsVoxelsAreRead) {
  for (const float slope : {0.0f, 1.0f, 2.5f}) {
    SCOPED_TRACE(slope);
    expect_clean_error(".nii", rgb_nifti(slope), StatusCode::kInvalidInput, "3-component pixels");
  }
}

// metaimage-crash-fe1c6f8b30ae and -b38bc54da469: an empty ElementDataFile, which ITK's MetaIO
// opened as the folder the header is in and then tried to allocate 2^63 bytes for.
TEST(FuzzRegression, MetaImageWithAnEmptyDataFileNameGivesACleanError) {
  expect_clean_error(".mha",
                     "ObjectType = Image\nNDims = 3\nBinaryData = True\nCompressedData = True\n"
                     "DimSize = 4 4 4\nElementType = MET_SHORT\nElementDataFile = \n@c```b`f`",
                     StatusCode::kInvalidInput, "ElementDataFile");
}

// metaimage-timeout-24394b1551d4: NDims = 888...888 3 kept ITK's MetaIO reading for minutes.
TEST(FuzzRegression, MetaImageWithAHugeNDimsGivesACleanErrorAtOnce) {
  expect_clean_error(".mha",
                     "ObjectType = Image\nNDims = " + std::string(78, '8') +
                         " 3\nBinaryData = True\nDimSize = 4 0 4\nElementType = MET_UCHAR\n"
                         "ElementDataFile = LOCAL\n",
                     StatusCode::kInvalidInput, "NDims");
}

// metaimage-timeout-084a24f7ec3d (CI's fixed-seed run): the case above with ':' inserted
// before '='. MetaIO takes '=' and ':' as separators, skips any white space before a key and
// searches for the value across lines; the check must read the header the same way. Each
// spelling below once reached MetaIO with a huge or negative NDims, or would have.
TEST(FuzzRegression, MetaImageNDimsIsCheckedHoweverMetaIOWouldReadIt) {
  const std::string rest = "\nBinaryData = True\nDimSize = 4 4 4\nElementType = MET_UCHAR\n"
                           "ElementDataFile = LOCAL\n";
  const std::vector<std::string> spellings = {
      "NDims :=" + std::string(78, '8'), "NDims : 88888888", "NDims:1e70", "\vNDims = 99999",
      "NDims\n= 123456", "NDims = -3", "NDims = 2.5", "NDims = 0", "NDims = 17", "NDims = nan",
      " \tNDims\t=\t99999"};
  for (const std::string& ndims : spellings) {
    SCOPED_TRACE(ndims);
    const auto start = std::chrono::steady_clock::now();
    expect_clean_error(".mha", "ObjectType = Image\n" + ndims + rest, StatusCode::kInvalidInput, "NDims");
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  }
  // A second NDims overrides the first in MetaIO: each one is checked.
  expect_clean_error(".mha", "ObjectType = Image\nNDims = 3\nNDims = 70000" + rest,
                     StatusCode::kInvalidInput, "NDims");
  // A header line MetaIO cannot read (getline(s, 500) fails the stream on it).
  expect_clean_error(".mha", "ObjectType = Image\nNDims = 3\nComment = " + std::string(600, 'x') + rest,
                     StatusCode::kInvalidInput, "499");
  // A key MetaIO would strcpy into its 255-byte field name (metaimage-crash-40fe366bacba).
  expect_clean_error(".mha", "ObjectType = Image\nNDims = 3\n" + std::string(300, 'K') + " = 1" + rest,
                     StatusCode::kInvalidInput, "254");
}

// The same tokenizer accepts what MetaIO accepts: ':' separators, tabs, CRLF line ends and
// white space before keys read as a normal image.
TEST(FuzzRegression, MetaImageHeaderSpelledAsMetaIOAllowsStillReads) {
  testing::TempDir dir;
  const std::string path = dir.file("colon.mha");
  std::string voxels(2 * 3 * 4, '\0');
  voxels[5] = 2;
  voxels[17] = 7;
  testing::write_bytes(path, "ObjectType: Image\r\n  NDims:\t3\r\nBinaryData = True\r\n"
                             "ElementSpacing : 0.5 1 2\r\nDimSize: 2 3 4\r\n"
                             "ElementType =MET_UCHAR\r\nElementDataFile : LOCAL\r\n" + voxels);
  auto img = read_label_image(path);
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->volume.dims[0], 2);
  EXPECT_EQ(img->volume.dims[2], 4);
  EXPECT_DOUBLE_EQ(img->volume.spacing[2], 2.0);
  EXPECT_EQ(img->volume.at(1, 2, 0), 2);
  EXPECT_EQ(img->volume.at(1, 2, 2), 7);
}

// metaimage-crash-578faa696262 (CI's fuzz run): an ElementDataFile "pattern" whose range words
// are not numbers made MetaIO divide by zero. Malformed patterns and LISTs are refused; a slice
// pattern and a LIST as MetaIO writes them still read.
TEST(FuzzRegression, MetaImageFilePatternsAreCheckedAndGoodOnesRead) {
  const std::string head = "ObjectType = Image\nNDims = 3\nBinaryData = True\nDimSize = 2 2 3\nElementType = MET_UCHAR\n";
  for (const std::string bad : {"s%d.raw 1 3 0", "s%d.raw = 3", "s%s.raw 1 3 1", "s%d%d.raw 1 3 1", "s%d.raw 3 1 1",
                                "s%d.raw", "s%00005d.raw 1 3 1", "LIST 0D", "LIST 9D", "LISTX", "LIST 2D extra"}) {
    SCOPED_TRACE(bad);
    expect_clean_error(".mhd", head + "ElementDataFile = " + bad + "\n", StatusCode::kInvalidInput, "ElementDataFile");
  }
  testing::TempDir dir;
  for (int k = 1; k <= 3; ++k) {
    std::string slice(4, '\0');
    slice[k % 4] = static_cast<char>(k);
    testing::write_bytes(dir.file("s0" + std::to_string(k) + ".raw"), slice);
  }
  const std::string pattern = dir.file("pattern.mhd"), list = dir.file("list.mhd");
  testing::write_bytes(pattern, head + "ElementDataFile = s%02d.raw 1 3 1\n");
  testing::write_bytes(list, head + "ElementDataFile = LIST 2D\ns01.raw\ns02.raw\ns03.raw\n");
  for (const std::string& path : {pattern, list}) {
    SCOPED_TRACE(path);
    auto img = read_label_image(path);
    ASSERT_TRUE(img.ok()) << img.status().message();
    EXPECT_EQ(img->volume.dims[2], 3);
    EXPECT_EQ(img->volume.at(1, 0, 0), 1);  // slice 1: byte 1
    EXPECT_EQ(img->volume.at(0, 1, 1), 2);  // slice 2: byte 2
    EXPECT_EQ(img->volume.at(1, 1, 2), 3);  // slice 3: byte 3
  }
}

// The files a detached MetaImage header names must exist, and hold the voxels, before a buffer is
// allocated for them (metaimage-crash-bea0b12c0ff6: ElementDataFile "LOCset = 1 2 3", a name with
// spaces and no file, and DimSize 33333333333334 4 4, asked for 64 GiB first).
TEST(FuzzRegression, MetaImageDataFilesAreFoundBeforeTheirVoxelsAreAllocated) {
  const std::string head = "ObjectType = Image\nNDims = 3\nBinaryData = True\nElementType = MET_UCHAR\n";
  expect_clean_error(".mhd", head + "DimSize = 33333333333334 4 4\nElementDataFile = LOCset = 1 2 3\n",
                     StatusCode::kIoError, "is missing");
  testing::TempDir dir;
  for (int k = 1; k <= 3; ++k) testing::write_bytes(dir.file("s0" + std::to_string(k) + ".raw"), std::string(4, '\1'));
  const std::string missing = dir.file("missing.mhd"), short_slices = dir.file("short.mhd"), spaced = dir.file("spaced.mhd");
  testing::write_bytes(missing, head + "DimSize = 2 2 4\nElementDataFile = s%02d.raw 1 4 1\n");
  testing::write_bytes(short_slices, head + "DimSize = 2 2 3000000\nElementDataFile = s%02d.raw 1 3 1\n");
  testing::write_bytes(dir.file("a b.raw"), std::string(8, '\1'));
  testing::write_bytes(spaced, head + "DimSize = 2 2 2\nElementDataFile = a b.raw\n");
  const std::string list_missing = dir.file("list_missing.mhd"), list_short = dir.file("list_short.mhd");
  testing::write_bytes(list_missing, head + "DimSize = 2 2 3\nElementDataFile = LIST\ns01.raw\n  s09.raw\ns03.raw\n");
  testing::write_bytes(list_short, head + "DimSize = 40000 40000 40\nElementDataFile = LIST 2D\ns01.raw\ns02.raw\n");
  for (const auto& [path, mention] : {std::pair{missing, "s04.raw' is missing"}, std::pair{short_slices, "too few"},
                                      std::pair{list_missing, "s09.raw' is missing"},
                                      std::pair{list_short, "names 2 files where DimSize needs 40"}}) {
    SCOPED_TRACE(path);
    auto img = read_label_image(path);
    ASSERT_FALSE(img.ok());
    EXPECT_EQ(img.status().code(), StatusCode::kIoError);
    EXPECT_EQ(img.status().message().rfind(path + ": ", 0), 0u) << img.status().message();
    EXPECT_NE(img.status().message().find(mention), std::string::npos) << img.status().message();
  }
  auto img = read_label_image(spaced);  // one file whose name has a space, as MetaIO reads it
  ASSERT_TRUE(img.ok()) << img.status().message();
  EXPECT_EQ(img->volume.at(1, 1, 1), 1);
}

TEST(FuzzRegression, FoundInputsGiveACleanError) {
  testing::TempDir dir;
  for (const auto& c : kCases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir.file(std::string("input") + c.ext);
    testing::write_bytes(path, c.bytes);
    auto img = read_label_image(path);
    ASSERT_FALSE(img.ok()) << "accepted";
    EXPECT_EQ(img.status().code(), c.code) << img.status().message();
    EXPECT_EQ(img.status().message().rfind(path + ": ", 0), 0u) << img.status().message();
    EXPECT_EQ(img.status().message().find('\n'), std::string::npos) << img.status().message();
  }
}

}  // namespace
}  // namespace labelmesh::io
