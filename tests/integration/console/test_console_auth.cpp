// The console's password hashes, sessions, login lock-out and cookie
// parsing (tools/gpt-console/users.hpp, sessions.hpp).
#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>
#include <string>

#include "sessions.hpp"
#include "users.hpp"

using namespace gpt::console;

TEST(ConsoleAuth, HashVerifiesOnlyItsPassword) {
  const std::string h = hash_password("s3cret pass", 100000);
  EXPECT_EQ(hash_problem(h), "");
  EXPECT_EQ(h.rfind("pbkdf2-sha256$100000$", 0), 0u) << h;
  EXPECT_TRUE(verify_password("s3cret pass", h));
  EXPECT_FALSE(verify_password("s3cret pasS", h));
  EXPECT_FALSE(verify_password("", h));
  // A fresh salt each time: the same password never gives the same hash.
  EXPECT_NE(hash_password("s3cret pass", 100000), h);
}

TEST(ConsoleAuth, MalformedHashesAreNamedAndNeverMatch) {
  const std::string good = hash_password("pw", 100000);
  const std::string salt_key = good.substr(std::string("pbkdf2-sha256$100000$").size());
  for (const std::string& bad : {std::string(""), std::string("plain"), "sha1$100000$" + salt_key,
                                "pbkdf2-sha256$99$" + salt_key, "pbkdf2-sha256$1e6$" + salt_key,
                                "pbkdf2-sha256$100000$AAAA$" + salt_key.substr(salt_key.find('$') + 1),
                                good + "$extra", good.substr(0, good.size() - 4)}) {
    EXPECT_NE(hash_problem(bad), "") << bad;
    EXPECT_FALSE(verify_password("pw", bad)) << bad;
  }
}

TEST(ConsoleAuth, SessionsAreRandomLiveAndEnd) {
  Sessions s(3600);
  std::set<std::string> tokens;
  for (int i = 0; i < 100; ++i) tokens.insert(s.create("u" + std::to_string(i)));
  EXPECT_EQ(tokens.size(), 100u);
  const std::string t = s.create("anna");
  EXPECT_EQ(t.size(), 32u);
  EXPECT_EQ(t.find_first_not_of("0123456789abcdef"), std::string::npos);
  ASSERT_TRUE(s.user_of(t));
  EXPECT_EQ(*s.user_of(t), "anna");
  EXPECT_FALSE(s.user_of(std::string(32, '0')));
  EXPECT_FALSE(s.user_of(""));
  EXPECT_EQ(s.end(t).value_or(""), "anna");
  EXPECT_FALSE(s.user_of(t));
  EXPECT_FALSE(s.end(t));
}

TEST(ConsoleAuth, SessionsExpire) {
  Sessions s(0.05);
  const std::string t = s.create("anna");
  EXPECT_TRUE(s.user_of(t));
  std::this_thread::sleep_for(std::chrono::milliseconds(120));
  EXPECT_FALSE(s.user_of(t));
  EXPECT_EQ(s.count("anna"), 0);
}

TEST(ConsoleAuth, AnOperatorHoldsAtMostSixteenSessions) {
  Sessions s(3600);
  const std::string first = s.create("anna");
  for (int i = 1; i < kMaxSessionsPerUser; ++i) s.create("anna");
  EXPECT_EQ(s.count("anna"), kMaxSessionsPerUser);
  EXPECT_TRUE(s.user_of(first));
  s.create("anna");
  EXPECT_EQ(s.count("anna"), kMaxSessionsPerUser);
  EXPECT_FALSE(s.user_of(first)) << "the oldest session must go";
}

TEST(ConsoleAuth, FiveFailuresLockOneAddressOut) {
  Sessions s(3600);
  for (int i = 0; i < kMaxFailures - 1; ++i) {
    s.failed("10.0.0.1");
    EXPECT_EQ(s.locked_for_s("10.0.0.1"), 0.0) << i;
  }
  s.failed("10.0.0.1");
  EXPECT_GT(s.locked_for_s("10.0.0.1"), kLockout_s - 1.0);
  EXPECT_LE(s.locked_for_s("10.0.0.1"), kLockout_s);
  EXPECT_EQ(s.locked_for_s("10.0.0.2"), 0.0);
  // A success elsewhere clears only that address.
  s.failed("10.0.0.2");
  s.succeeded("10.0.0.2");
  for (int i = 0; i < kMaxFailures - 1; ++i) s.failed("10.0.0.2");
  EXPECT_EQ(s.locked_for_s("10.0.0.2"), 0.0);
}

TEST(ConsoleAuth, CookieValue) {
  EXPECT_EQ(cookie_value("gpt_session=abc", "gpt_session"), "abc");
  EXPECT_EQ(cookie_value("a=1; gpt_session=abc; b=2", "gpt_session"), "abc");
  EXPECT_EQ(cookie_value("a=1;gpt_session=abc", "gpt_session"), "abc");
  EXPECT_EQ(cookie_value("xgpt_session=abc; gpt_sessionx=def", "gpt_session"), "");
  EXPECT_EQ(cookie_value("", "gpt_session"), "");
  EXPECT_EQ(cookie_value(nullptr, "gpt_session"), "");
}

TEST(ConsoleAuth, Names) {
  EXPECT_TRUE(valid_name("therapist-anna.2_b"));
  EXPECT_FALSE(valid_name(""));
  EXPECT_FALSE(valid_name(std::string(33, 'a')));
  EXPECT_FALSE(valid_name("a b"));
  EXPECT_FALSE(valid_name("a/b"));
}
