// The protocol's message types are one list (net::kMessageTypes); every
// place that must know each type follows it. This test fails when one of
// them lacks a type: the generic codec, the document's payload table, the
// independent encoder tools/wire_golden.py, and the fuzzer's seed corpus.
// (Which side takes which type is the list's `from`; tests/link checks the
// links count the other side's types as wrong_type.)

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "splitloop/net/auth.hpp"
#include "splitloop/net/wire.hpp"
#include "support/test_support.hpp"

namespace splitloop::net {
namespace {

std::string read(const std::string& relative) {
  std::ifstream f(test::source_path(relative));
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string bytes_text(const MessageType& m) {
  return m.per_joint == 0 ? cat(m.fixed) : cat(m.fixed, " + ", m.per_joint, " n");
}

TEST(MessageTypes, TheListIsOneEntryPerTypeByte) {
  std::set<std::string_view> names;
  int found = 0;
  for (int b = 0; b < 256; ++b) {
    const MessageType* m = message_type(static_cast<std::uint8_t>(b));
    if (!m) continue;
    ++found;
    EXPECT_EQ(static_cast<int>(m->type), b);
    EXPECT_TRUE(names.insert(m->name).second) << m->name << " twice";
  }
  EXPECT_EQ(found, kMsgTypeCount);
}

TEST(MessageTypes, EveryTypeGoesThroughTheGenericCodec) {
  crypto_init();
  MacKey key;
  key.bytes.fill(7);
  key.present = true;
  for (const MessageType& m : kMessageTypes) {
    SCOPED_TRACE(m.name);
    const std::optional<Payload> blank = blank_payload(m.type, 3);
    ASSERT_TRUE(blank.has_value()) << "blank_payload lacks the type";
    for (const MacKey& k : {MacKey{}, key}) {
      Header h;
      h.type = m.type;
      h.joints = 3;
      std::array<std::uint8_t, kMaxDatagram> buf{}, again{};
      const std::size_t n = encode_payload(h, *blank, k, buf);
      ASSERT_EQ(n, kHeaderSize + payload_size(m.type, 3) + (k.present ? kTagSize : 0))
          << "encode_payload lacks the type, or its size is not the list's";
      Header back;
      ASSERT_EQ(decode_header({buf.data(), n}, back), WireError::kNone);
      ASSERT_EQ(verify({buf.data(), n}, back, k), WireError::kNone);
      Payload p;
      ASSERT_EQ(decode_payload({buf.data(), n}, back, p), WireError::kNone)
          << "decode_payload lacks the type";
      ASSERT_EQ(encode_payload(back, p, k, again), n);
      EXPECT_TRUE(
          std::equal(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n), again.begin()));
    }
  }
}

TEST(MessageTypes, TheDocumentsPayloadTableHasEveryTypeWithItsSize) {
  const std::string doc = read("docs/wire-protocol.md");
  for (const MessageType& m : kMessageTypes) {
    const std::string direction = m.from == Side::kRc          ? "RC → MC"
                                  : m.from == Side::kMc        ? "MC → RC"
                                  : m.from == Side::kCommander ? "commander → node"
                                                               : "node → commander";
    const std::string row = cat("| ", m.name, " | ", direction, " | ", bytes_text(m), " |");
    EXPECT_NE(doc.find(row), std::string::npos) << "docs/wire-protocol.md lacks the row " << row;
    EXPECT_NE(doc.find(cat(static_cast<int>(m.type), " ", m.name)), std::string::npos)
        << "the header's type list lacks " << m.name;
  }
}

TEST(MessageTypes, TheIndependentEncoderKnowsEveryType) {
  const std::string py = read("tools/wire_golden.py");
  for (const MessageType& m : kMessageTypes) {
    // NAME = value, one line per type (tools/wire_golden.py's constants)
    const std::string line = cat("\n", m.name, " = ", static_cast<int>(m.type), "\n");
    EXPECT_NE(py.find(line), std::string::npos) << "tools/wire_golden.py lacks " << m.name;
  }
}

TEST(MessageTypes, TheFuzzerHasASeedOfEveryType) {
  std::set<int> seen;
  for (const auto& e :
       std::filesystem::directory_iterator(test::source_path("fuzz/corpus/wire_fuzz"))) {
    std::ifstream f(e.path(), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), {});
    if (bytes.size() > 1 + 5)
      seen.insert(static_cast<std::uint8_t>(bytes[1 + 5]));  // mode byte, then the header's type
  }
  for (const MessageType& m : kMessageTypes)
    EXPECT_TRUE(seen.count(static_cast<int>(m.type))) << "fuzz/corpus/wire_fuzz has no " << m.name;
}

}  // namespace
}  // namespace splitloop::net
