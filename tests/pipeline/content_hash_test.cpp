#include "evbatch/pipeline/content_hash.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <xxhash.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace evbatch::pipeline {
namespace {

// Independent formatting of the library's raw 128-bit value: high 64 bits first.
std::string reference_hex(std::string_view bytes) {
  const XXH128_hash_t hash = XXH3_128bits(bytes.data(), bytes.size());
  char text[33];
  std::snprintf(text, sizeof(text), "%016llx%016llx", static_cast<unsigned long long>(hash.high64),
                static_cast<unsigned long long>(hash.low64));
  return text;
}

TEST(ContentHash, MatchesXxh3OfEmptyAndAbc) {
  for (const std::string input : {"", "abc"}) {
    const std::string hex = content_hash_hex(input);
    EXPECT_EQ(hex, reference_hex(input)) << "input '" << input << "'";
    EXPECT_EQ(hex.size(), kContentHashHexLength);
    EXPECT_TRUE(is_content_hash_hex(hex)) << hex;
  }
}

TEST(ContentHash, EmptyInputMatchesPublishedXxh3_128Vector) {
  // XXH3_128bits("") from the xxHash reference (`xxh128sum` of an empty file): pins the hex
  // layout and the algorithm across library versions, since cache keys must stay stable.
  EXPECT_EQ(content_hash_hex(""), "99aa06d3014798d86001c324468d497f");
}

TEST(ContentHash, EqualInputsEqualHashesDifferentInputsDiffer) {
  EXPECT_EQ(content_hash_hex("skeleton"), content_hash_hex(std::string("skele") + "ton"));
  EXPECT_NE(content_hash_hex("abc"), content_hash_hex("abd"));
  EXPECT_NE(content_hash_hex("abc"), content_hash_hex("abc "));
  EXPECT_NE(content_hash_hex(""), content_hash_hex(std::string(1, '\0')));
}

TEST(ContentHash, RecognisesHexShape) {
  EXPECT_TRUE(is_content_hash_hex(std::string(32, 'a')));
  EXPECT_FALSE(is_content_hash_hex(std::string(31, 'a')));
  EXPECT_FALSE(is_content_hash_hex(std::string(32, 'A')));
  EXPECT_FALSE(is_content_hash_hex(std::string(30, '0') + "/."));
}

TEST(ContentHasher, StreamingEqualsOneShot) {
  std::string data;
  for (int i = 0; i < 5000; ++i) data += static_cast<char>((i * 131) % 251);
  ContentHasher hasher;
  for (std::size_t start = 0; start < data.size(); start += 777) {
    hasher.update(std::string_view(data).substr(start, 777));
  }
  EXPECT_EQ(hasher.hex(), content_hash_hex(data));
  EXPECT_EQ(hasher.hex(), hasher.hex()) << "hex() must not consume the state";
  EXPECT_EQ(ContentHasher().hex(), content_hash_hex(""));
}

TEST(ContentHasher, UpdateFileHashesTheFileContents) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("evbatch_hash_test_" + std::to_string(::getpid()) + ".bin"))
                               .string();
  std::string data(3 << 20, '\0');  // spans several read chunks
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i * 7 + (i >> 11));
  {
    std::ofstream out(path, std::ios::binary);
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
  }
  ContentHasher hasher;
  hasher.update("prefix").update_file(path);
  EXPECT_EQ(hasher.hex(), content_hash_hex("prefix" + data));
  std::filesystem::remove(path);
}

TEST(ContentHasher, UnreadableFileThrowsNamingIt) {
  const std::string missing = "/nonexistent/evbatch/mesh.off";
  ContentHasher hasher;
  try {
    hasher.update_file(missing);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(missing), std::string::npos) << error.what();
  }
  // A directory opens but cannot be read.
  const std::string directory = std::filesystem::temp_directory_path().string();
  try {
    hasher.update_file(directory);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(directory), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace evbatch::pipeline
