// Tests of relabel and parse_relabel_options (--labels-only, --merge).
#include "labelmesh/io/relabel.h"

#include <gtest/gtest.h>

#include <set>

namespace labelmesh::io {
namespace {

LabelVolume volume_with(const std::vector<Label>& labels) {
  LabelVolume v;
  v.dims = {static_cast<std::int64_t>(labels.size()), 1, 1};
  v.labels = labels;
  return v;
}

TEST(Relabel, OnlyKeepsListedLabels) {
  auto v = volume_with({0, 3, 4, 5, 7, 3, 9});
  RelabelOptions o;
  o.only = {3, 5, 7};
  ASSERT_TRUE(relabel(v, o).ok());
  EXPECT_EQ(v.labels, (std::vector<Label>{0, 3, 0, 5, 7, 3, 0}));
}

TEST(Relabel, MergeThenOnly) {
  auto v = volume_with({0, 3, 4, 5, 7, 4, 9});
  RelabelOptions o;
  o.merges = {{4, 5}, {9, 3}};
  ASSERT_TRUE(relabel(v, o).ok());
  EXPECT_EQ(v.labels, (std::vector<Label>{0, 3, 5, 5, 7, 5, 3}));
  // Merging into a new id, then keeping only it (the keep-list sees labels after merging).
  auto w = volume_with({1, 2, 3});
  RelabelOptions p;
  p.merges = {{1, 10}, {2, 10}};
  p.only = {10};
  ASSERT_TRUE(relabel(w, p).ok());
  EXPECT_EQ(w.labels, (std::vector<Label>{10, 10, 0}));
}

TEST(Relabel, ErrorsLeaveTheVolumeUnchanged) {
  const std::vector<Label> labels{0, 3, 4, 5};
  auto expect_error = [&](const RelabelOptions& o, const std::string& needle) {
    auto v = volume_with(labels);
    Status s = relabel(v, o);
    ASSERT_FALSE(s.ok()) << needle;
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_NE(s.message().find(needle), std::string::npos) << s.message();
    EXPECT_EQ(v.labels, labels);
  };
  RelabelOptions o;
  o.only = {3, 8};
  expect_error(o, "label 8 does not occur");
  o = {};
  o.merges = {{6, 3}};
  expect_error(o, "label 6 does not occur");
  o = {};
  o.merges = {{3, 4}, {4, 5}};
  expect_error(o, "chains");
  o = {};
  o.merges = {{3, 4}, {3, 5}};
  expect_error(o, "already merged into 4");
  o = {};
  o.merges = {{4, 5}};
  o.only = {4};
  expect_error(o, "label 4 does not occur in the volume (after merges)");
  o = {};
  o.only = {0};
  expect_error(o, "must be > 0");
}

TEST(Relabel, ParseOptions) {
  auto o = parse_relabel_options(" 3, 5,7 ,3", {"4:5", " 9 : 2 "});
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o->only, (std::vector<Label>{3, 5, 7}));
  ASSERT_EQ(o->merges.size(), 2u);
  EXPECT_EQ(o->merges[0], (std::pair<Label, Label>{4, 5}));
  EXPECT_EQ(o->merges[1], (std::pair<Label, Label>{9, 2}));
  auto none = parse_relabel_options("", {});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->only.empty());
  EXPECT_TRUE(none->merges.empty());
  for (const std::string bad : {"3,,5", "3,x", "-1", "0", "3,5,", "2147483648"}) {
    auto r = parse_relabel_options(bad, {});
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("'" + bad + "'"), std::string::npos)
        << r.status().message();
  }
  for (const std::string bad : {"4", "4:", ":5", "4:5:6", "a:b", "4:0", "4-5"}) {
    auto r = parse_relabel_options("", {bad});
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("'" + bad + "'"), std::string::npos)
        << r.status().message();
  }
}

}  // namespace
}  // namespace labelmesh::io
