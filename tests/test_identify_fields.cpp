// The field table of IdentifyOptions (identify_fields.hpp): complete, each member once, and the flags
// and validate_options driven by it.
#include "motortune/identify_fields.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "../src/identify/fit_data.hpp"
#include "identify_options.hpp"
#include "motortune/error.hpp"
#include "support/member_count.hpp"

namespace motortune {
namespace {

// IdentifyOptions' members, counted by the compiler.
constexpr std::size_t kIdentifyOptionsMembers = test_support::member_count<IdentifyOptions>();

double inside(const IdentifyField& f) {
  const FieldDomain& d = f.domain;
  if (d.integer) return d.lo + 3.0;
  return d.lo + 0.25;
}

double outside(const IdentifyField& f) {
  const FieldDomain& d = f.domain;
  return d.integer ? d.lo - 1.0 : d.lo - 0.25;  // every row has a lower bound
}

std::string text(double x) { return nlohmann::json(x).dump(); }

// The options from flags (identify's, parsed in process).
IdentifyOptions from_flags(const std::vector<std::string>& args, bool identify = true) {
  CLI::App app;
  cli::IdentifyFlags flags;
  cli::add_identify_flags(app, flags, identify);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  app.parse(reversed);
  return cli::identify_options(flags, cli::LogOptions{});
}

TEST(IdentifyFields, EveryMemberIsARowOrHandWrittenExactlyOnce) {
  static_assert(kIdentifyOptionsMembers >= 10, "the member count must see through IdentifyOptions' members");
  EXPECT_EQ(kIdentifyOptionsMembers, identify_fields().size() + std::size(kHandWrittenIdentifyFields));
  std::set<std::string> keys, flags;
  std::set<const void*> members;
  const IdentifyOptions options;
  for (const IdentifyField& f : identify_fields()) {
    EXPECT_TRUE(keys.insert(f.key).second) << f.key << " twice";
    EXPECT_NE(f.number == nullptr, f.whole == nullptr) << f.key;
    EXPECT_EQ(f.whole != nullptr, f.domain.integer) << f.key;
    const void* member = f.number != nullptr ? static_cast<const void*>(&(options.*f.number))
                                             : static_cast<const void*>(&(options.*f.whole));
    EXPECT_TRUE(members.insert(member).second) << f.key << ": member twice";
    if (f.flag != nullptr) {
      EXPECT_TRUE(flags.insert(f.flag).second) << f.flag;
    }
    EXPECT_EQ(field_problem(f, get_field(f, options)), "") << f.key << ": the default is in the domain";
    EXPECT_EQ(f.number != nullptr ? find_identify_field(f.number) : find_identify_field(f.whole), &f);
  }
  EXPECT_NO_THROW(identification::validate_options(IdentifyOptions{}));
}

TEST(IdentifyFields, ValidateOptionsRejectsEachRowsOutOfDomainValueNamingTheOption) {
  for (const IdentifyField& f : identify_fields()) {
    std::vector<double> bad{outside(f)};
    if (f.number != nullptr) bad.insert(bad.end(), {std::nan(""), -INFINITY});
    if (f.number != nullptr && !f.domain.infinity) bad.push_back(INFINITY);
    for (const double x : bad) {
      IdentifyOptions o;
      set_field(f, o, x);
      try {
        identification::validate_options(o);
        ADD_FAILURE() << f.key << " = " << x << " passed";
      } catch (const InvalidArgument& e) {
        EXPECT_EQ(std::string(e.what()), std::string(f.key) + " " + field_problem(f, x));
      }
    }
  }
  EXPECT_EQ(field_problem(*find_identify_field(&IdentifyOptions::max_delay_samples), 20000.0),
            "must be a whole number in 0..10000");
  EXPECT_EQ(field_problem(*find_identify_field(&IdentifyOptions::max_iterations), 0.0), "must be a whole number >= 1");
}

TEST(IdentifyFields, EachFlagSetsItsRowsMemberAndIsCheckedNamingTheFlag) {
  int flags = 0;
  for (const IdentifyField& f : identify_fields()) {
    if (f.flag == nullptr) continue;
    ++flags;
    const std::string value = f.whole != nullptr ? std::to_string(static_cast<int>(inside(f))) : text(inside(f));
    const IdentifyOptions o = from_flags({std::string(f.flag) + "=" + value});
    EXPECT_EQ(get_field(f, o), inside(f)) << f.flag;
    // Every other row keeps its default.
    for (const IdentifyField& g : identify_fields())
      if (&g != &f) {
        EXPECT_EQ(get_field(g, o), get_field(g, IdentifyOptions{})) << f.flag << " moved " << g.key;
      }
    const double x = outside(f);
    const std::string bad = f.whole != nullptr ? std::to_string(static_cast<int>(x)) : text(x);
    try {
      from_flags({std::string(f.flag) + "=" + bad});
      ADD_FAILURE() << f.flag << " " << bad << " passed";
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(std::string(e.what()), std::string(f.flag) + ": " + f.key + " " + field_problem(f, x));
    }
  }
  EXPECT_EQ(flags, 5);
  // autotune: --fit-horizon for the shooting horizon, and no --u-max of identify's own.
  EXPECT_EQ(from_flags({"--fit-horizon=0.5"}, false).horizon, 0.5);
  EXPECT_THROW(from_flags({"--u-max=12"}, false), CLI::ParseError);
}

TEST(IdentifyFields, FlagHelpCarriesUnitDomainAndDefault) {
  CLI::App app;
  cli::IdentifyFlags flags;
  cli::add_identify_flags(app, flags);
  const std::string help = app.help();
  EXPECT_NE(help.find("largest input delay searched [samples], a whole number in 0..10000 (default 10)"),
            std::string::npos)
      << help;
  for (const IdentifyField& f : identify_fields())
    if (f.flag != nullptr) {
      EXPECT_NE(help.find(std::string(f.help) + " " + field_help(f)), std::string::npos) << f.flag;
    }
}

}  // namespace
}  // namespace motortune
