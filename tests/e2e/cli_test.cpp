// The evbatch command line: help, version, and usage and config errors (exit status 2, the
// problem named on stderr). Needs no meshes: a bad config fails before any model is read.

#include <gtest/gtest.h>

#include "e2e_support.h"

namespace evbatch::e2e {
namespace {

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(E2eCli, HelpAndVersion) {
  TempDir dir("cli");
  const ProcessResult help = run_evbatch({"--help"}, dir.path());
  EXPECT_EQ(help.exit_code, 0) << help.err;
  EXPECT_TRUE(contains(help.out, "--config")) << help.out;
  EXPECT_TRUE(contains(help.out, "--resume")) << help.out;
  EXPECT_TRUE(contains(help.out, "skeleton")) << help.out;

  const ProcessResult version = run_evbatch({"--version"}, dir.path());
  EXPECT_EQ(version.exit_code, 0) << version.err;
  EXPECT_EQ(version.out.rfind("evbatch ", 0), 0u) << version.out;
  EXPECT_GT(version.out.size(), std::string("evbatch \n").size()) << version.out;

  const ProcessResult sub_help = run_evbatch({"skeleton", "--help"}, dir.path());
  EXPECT_EQ(sub_help.exit_code, 0) << sub_help.err;
  EXPECT_TRUE(contains(sub_help.out, "--json")) << sub_help.out;
}

TEST(E2eCli, BadConfigExitsTwoNamingTheJsonPath) {
  TempDir dir("cli");
  const nlohmann::json config = {
      {"name", "bad"},
      {"models", {{{"id", "a"}, {"mesh", "a.off"}}, {{"id", "b"}, {"mesh", "b.off"}}}},
      {"output_dir", "out"},
      {"matching", {{"search", {{"epsilon_cc", 0.5}}}}}};
  const fs::path path = dir / "bad.json";
  write_bytes(path, config.dump(2));
  const ProcessResult r = run_evbatch({"--config", path.string()}, dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "/matching/search/epsilon_cc")) << r.err;
  EXPECT_TRUE(contains(r.err, path.string())) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out")) << "a rejected config must not start a run";

  nlohmann::json wrong_type = config;
  wrong_type.erase("matching");
  wrong_type["skeleton"] = {{"mcf", {{"max_iterations", "x"}}}};
  write_bytes(path, wrong_type.dump(2));
  const ProcessResult t = run_evbatch({"--config", path.string()}, dir.path());
  EXPECT_EQ(t.exit_code, 2) << t.err;
  EXPECT_TRUE(contains(t.err, "/skeleton/mcf/max_iterations")) << t.err;

  write_bytes(path, "{\"name\": ");
  const ProcessResult j = run_evbatch({"--config", path.string()}, dir.path());
  EXPECT_EQ(j.exit_code, 2) << j.err;
  EXPECT_TRUE(contains(j.err, path.string())) << j.err;
  EXPECT_TRUE(contains(j.err, "invalid JSON")) << j.err;
}

TEST(E2eCli, MissingOrUnreadableConfigExitsTwo) {
  TempDir dir("cli");
  const ProcessResult none = run_evbatch({}, dir.path());
  EXPECT_EQ(none.exit_code, 2) << none.err;
  EXPECT_TRUE(contains(none.err, "--config")) << none.err;

  const ProcessResult threads_only = run_evbatch({"--threads", "2"}, dir.path());
  EXPECT_EQ(threads_only.exit_code, 2) << threads_only.err;
  EXPECT_TRUE(contains(threads_only.err, "--config")) << threads_only.err;

  const fs::path absent = dir / "absent.json";
  const ProcessResult missing = run_evbatch({"--config", absent.string()}, dir.path());
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_TRUE(contains(missing.err, absent.string())) << missing.err;

  const ProcessResult unknown = run_evbatch({"--no-such-flag"}, dir.path());
  EXPECT_EQ(unknown.exit_code, 2) << unknown.err;
  EXPECT_TRUE(contains(unknown.err, "--no-such-flag")) << unknown.err;
}

// Every subcommand's bad arguments exit 2 with a message naming the argument, before any file
// is written.
TEST(E2eCli, BadSubcommandArgumentsExitTwoNamingThem) {
  TempDir dir("cli-args");
  const fs::path run = dir / "run";
  fs::create_directories(run);
  const auto expect_usage = [&](const std::vector<std::string>& args, const std::string& named) {
    const ProcessResult r = run_evbatch(args, dir.path());
    EXPECT_EQ(r.exit_code, 2) << args.front() << ": " << r.err;
    EXPECT_TRUE(contains(r.err, named)) << args.front() << ": " << r.err;
  };
  expect_usage({"tag", "--leave-one-out", "--run", run.string(), "--method", "bogus"}, "--method");
  expect_usage({"tag", "--leave-one-out", "--run", run.string()}, "--run");
  expect_usage({"tag"}, "MESH");
  expect_usage({"compatible", "--run", run.string(), "--pair", "a__b", "--out", (dir / "c").string()},
               "--pair a__b");
  expect_usage({"compatible", "--run", run.string(), "--pair", "a__b", "--out", (dir / "c").string(),
                "--method", "collection_consistency"},
               "--method");
  expect_usage({"merge"}, "--config");
  write_bytes(dir / "config.json", "{}");
  expect_usage({"--config", (dir / "config.json").string(), "--shard", "3/2"}, "--shard");
  EXPECT_FALSE(fs::exists(dir / "c"));
}

}  // namespace
}  // namespace evbatch::e2e
