// Determinism of extraction through the CLI: `evbatch skeleton MESH --json F` gives the same
// bytes every time, also after another mesh, and the same skeleton as a batch run exports.

#include <gtest/gtest.h>

#include "e2e_support.h"

namespace evbatch::e2e {
namespace {

using nlohmann::json;

TEST(E2eSkeleton, RepeatedExtractionIsByteIdentical) {
  const std::optional<fs::path> meshes = zoo_meshes_dir();
  if (!meshes) GTEST_SKIP() << "zoo meshes absent: run scripts/fetch-zoo-meshes.sh data/zoo";
  TempDir dir("skeleton");
  const fs::path cow = *meshes / "cow.off", elephant = *meshes / "elephant.off";
  auto extract = [&](const fs::path& mesh, const std::string& name) {
    const fs::path json_path = dir / (name + ".json"), obj_path = dir / (name + ".obj");
    const ProcessResult r = run_evbatch(
        {"skeleton", mesh.string(), "--json", json_path.string(), "--obj", obj_path.string()},
        dir / "logs");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("junctions"), std::string::npos) << r.out;
    return std::make_pair(read_bytes(json_path), read_bytes(obj_path));
  };
  const auto first = extract(cow, "cow1");
  const auto second = extract(cow, "cow2");
  const auto other = extract(elephant, "elephant");
  const auto after_other = extract(cow, "cow3");
  ASSERT_FALSE(first.first.empty());
  EXPECT_TRUE(first.first == second.first) << "cow skeleton JSON differs between two runs";
  EXPECT_TRUE(first.first == after_other.first) << "cow skeleton JSON differs after another mesh";
  EXPECT_TRUE(first.second == second.second) << "cow OBJ differs between two runs";
  EXPECT_TRUE(first.second == after_other.second) << "cow OBJ differs after another mesh";
  EXPECT_FALSE(first.first == other.first);

  const json skeleton = json::parse(first.first);
  ASSERT_TRUE(skeleton.contains("skeleton"));
  ASSERT_TRUE(skeleton.contains("features"));

  // A batch run (cache, thread pool) exports the same simplified skeleton and feature nodes.
  const json config = {{"name", "one"},
                       {"models", {model_entry("cow", cow, std::nullopt, "quadruped")}},
                       {"output_dir", "out"},
                       {"cache_dir", "cache"}};
  write_bytes(dir / "config.json", config.dump());
  const ProcessResult run = run_evbatch(
      {"--config", (dir / "config.json").string(), "--quiet", "--threads", "2"}, dir / "logs");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json exported = read_json(dir / "out" / "skeletons" / "cow.json");
  EXPECT_EQ(exported.at("skeleton"), skeleton.at("skeleton"));
  EXPECT_EQ(exported.at("features"), skeleton.at("features"));
  EXPECT_TRUE(read_bytes(dir / "out" / "skeletons" / "cow.obj") == first.second);
}

}  // namespace
}  // namespace evbatch::e2e
