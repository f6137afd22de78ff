// The field table of TuneSpec (tune_fields.hpp): complete, each member once, and the reader, the
// writer, the flags and validate_spec all driven by it.
#include "motortune/tune_fields.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "motortune/error.hpp"
#include "motortune/io/json_files.hpp"
#include "motortune/io/signal_spec.hpp"
#include "motortune/io/tune_json.hpp"
#include "support/member_count.hpp"
#include "tune_options.hpp"

namespace motortune {
namespace {

// TuneSpec's members, counted by the compiler (48 when this was written: a new member fails the test
// below until it gets a row or a hand-written entry).
constexpr std::size_t kTuneSpecMembers = test_support::member_count<TuneSpec>();

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// A value inside the row's domain and away from TuneSpec{}'s (a finite one).
double inside(const SpecField& f) {
  const FieldDomain& d = f.domain;
  if (std::string(f.key) == "sample_time") return 0.002;  // the default horizon must cover 10 samples
  if (d.integer) return d.lo + 2.0;
  if (d.lower != FieldDomain::Bound::kNone && d.upper != FieldDomain::Bound::kNone) return d.lo + 0.375 * (d.hi - d.lo);
  if (d.lower != FieldDomain::Bound::kNone) return d.lo + 0.25;
  return 2.5;  // any() and nonzero()
}

// A finite value outside the row's domain, or NaN when every finite value is inside.
double outside(const SpecField& f) {
  const FieldDomain& d = f.domain;
  if (d.integer) return d.lo + 0.5;
  if (d.upper != FieldDomain::Bound::kNone) return d.upper == FieldDomain::Bound::kInclusive ? d.hi + 1.0 : d.hi;
  if (d.lower != FieldDomain::Bound::kNone) return d.lower == FieldDomain::Bound::kInclusive ? d.lo - 1.0 : d.lo;
  if (d.nonzero) return 0.0;
  return std::nan("");
}

std::string json_number(double x) { return nlohmann::json(x).dump(); }

TEST(TuneFields, EveryMemberIsARowOrHandWrittenExactlyOnce) {
  static_assert(kTuneSpecMembers > 40, "the member count must see through TuneSpec's members");
  EXPECT_EQ(kTuneSpecMembers, spec_fields().size() + std::size(kHandWrittenSpecFields));
  std::set<std::string> keys, flags;
  std::set<const void*> members;  // each row's member in one TuneSpec
  const TuneSpec spec;
  for (const SpecField& f : spec_fields()) {
    EXPECT_TRUE(keys.insert(f.key).second) << f.key << " twice";
    EXPECT_NE(f.number == nullptr, f.whole == nullptr) << f.key << ": exactly one member";
    EXPECT_EQ(f.whole != nullptr, f.domain.integer) << f.key << ": an int member has a whole-number domain";
    const void* member = f.number != nullptr ? static_cast<const void*>(&(spec.*f.number))
                                             : static_cast<const void*>(&(spec.*f.whole));
    EXPECT_TRUE(members.insert(member).second) << f.key << ": member twice";
    if (f.flag != nullptr) {
      EXPECT_TRUE(flags.insert(f.flag).second) << f.flag << " twice";
      EXPECT_NE(f.help, nullptr) << f.key;
      EXPECT_NE(f.number, nullptr) << f.key << ": flags are doubles";
    }
    EXPECT_EQ(find_spec_field(f.key), &f);
    if (f.number != nullptr) {
      EXPECT_EQ(find_spec_field(f.number), &f);
    }
    // TuneSpec{} itself lies in every row's domain.
    EXPECT_EQ(field_problem(f, get_field(f, TuneSpec{})), "") << f.key;
  }
  EXPECT_NO_THROW(validate_spec(TuneSpec{}));
}

TEST(TuneFields, DomainsInWordsAndTheirChecks) {
  const SpecField& band = *find_spec_field("settling_band");
  EXPECT_EQ(describe(band.domain), "in (0, 1)");
  EXPECT_FALSE(in_domain(band.domain, 0.0));
  EXPECT_FALSE(in_domain(band.domain, 1.0));
  EXPECT_TRUE(in_domain(band.domain, 0.5));
  const SpecField& step = *find_spec_field("step");
  EXPECT_EQ(describe(step.domain), "finite and non-zero");
  EXPECT_EQ(describe(step.domain, false), "non-zero");
  EXPECT_FALSE(in_domain(step.domain, TuneSpec::kInf));
  const SpecField& overshoot = *find_spec_field("max_overshoot");
  EXPECT_EQ(describe(overshoot.domain), ">= 0");  // a limit may be +inf (none), so no "finite"
  EXPECT_TRUE(in_domain(overshoot.domain, TuneSpec::kInf));
  EXPECT_FALSE(in_domain(overshoot.domain, -TuneSpec::kInf));
  EXPECT_FALSE(in_domain(overshoot.domain, TuneSpec::kNaN));
  EXPECT_TRUE(in_domain(find_spec_field("max_settling_time")->domain, TuneSpec::kNaN));  // automatic
  EXPECT_EQ(describe(find_spec_field("noise_realizations")->domain), "a whole number in 1..64");
  EXPECT_EQ(field_problem(overshoot, -1.0, FieldSource::kJson), "must be >= 0 (null = none)");
  EXPECT_EQ(field_problem(*find_spec_field("horizon"), -1.0), "must be finite and >= 0 (0 = automatic)");
  EXPECT_EQ(unit_words("in/(out/s)"), "input units/(output units/s)");
  EXPECT_EQ(field_help(overshoot), "[%], >= 0 (default 5)");
}

TEST(TuneFields, ValidateSpecRejectsEachRowsOutOfDomainValueNamingTheField) {
  for (const SpecField& f : spec_fields()) {
    std::vector<double> bad{-TuneSpec::kInf};
    if (!f.domain.automatic) bad.push_back(TuneSpec::kNaN);
    if (!f.domain.infinity) bad.push_back(TuneSpec::kInf);
    if (!std::isnan(outside(f))) bad.push_back(outside(f));
    if (f.domain.integer) bad.push_back(f.domain.lo - 1.0);
    for (const double x : bad) {
      if (f.whole != nullptr && (!std::isfinite(x) || x != std::floor(x))) continue;  // not an int's value
      TuneSpec s;
      set_field(f, s, x);
      try {
        validate_spec(s);
        ADD_FAILURE() << f.key << " = " << x << " passed validate_spec";
      } catch (const InvalidArgument& e) {
        EXPECT_EQ(std::string(e.what()), std::string(f.key) + " " + field_problem(f, x)) << x;
      }
    }
  }
}

TEST(TuneFields, SpecJsonRejectsEachRowsOutOfDomainValueNamingFileKeyAndDomain) {
  int checked = 0;
  for (const SpecField& f : spec_fields()) {
    if (!f.json || std::isnan(outside(f))) continue;
    const double x = outside(f);
    const std::string text = "{\"" + std::string(f.key) + "\": " + json_number(x) + "}";
    try {
      io::parse_tune_spec_json(text, "spec.json");
      ADD_FAILURE() << text << " passed the reader";
    } catch (const DataError& e) {
      EXPECT_EQ(std::string(e.what()),
                "spec.json: " + std::string(f.key) + ": " + field_problem(f, x, FieldSource::kJson))
          << text;
      EXPECT_NE(std::string(e.what()).find(describe(f.domain, false)), std::string::npos) << e.what();
    }
    ++checked;
  }
  EXPECT_GE(checked, 25);  // every top-level key but the structured ones
  // A row of a structured key: the uncertainty's K.
  EXPECT_THROW(
      {
        try {
          io::parse_tune_spec_json(R"({"uncertainty": {"K": 0.95}})", "spec.json");
        } catch (const DataError& e) {
          EXPECT_EQ(std::string(e.what()), "spec.json: uncertainty.K: must be in [0, 0.9)");
          throw;
        }
      },
      DataError);
}

TuneSpec every_row_inside() {
  TuneSpec s;
  for (const SpecField& f : spec_fields()) set_field(f, s, inside(f));
  s.tune_filter = false;  // Tf is written as a number
  s.unmodelled = true;    // the uncertainty's rows are written
  return s;
}

void expect_rows_equal(const TuneSpec& a, const TuneSpec& b, bool json_only, const std::string& what) {
  for (const SpecField& f : spec_fields()) {
    if (json_only && !f.json) continue;
    EXPECT_TRUE(same(get_field(f, a), get_field(f, b)))
        << what << ": " << f.key << " " << get_field(f, a) << " vs " << get_field(f, b);
  }
}

TEST(TuneFields, WriteThenReadRoundTripsEveryWrittenRow) {
  // Finite values in every domain, none of them the default.
  const TuneSpec finite = every_row_inside();
  for (const SpecField& f : spec_fields())
    if (f.json) {
      EXPECT_FALSE(same(get_field(f, finite), get_field(f, TuneSpec{}))) << f.key << " is its default";
    }
  TuneSpec back = io::parse_tune_spec_json(io::dump_json(io::spec_to_json(finite)), "gains.json");
  for (const SpecField& f : spec_fields()) {
    // The feedforward gains are written to gains.json's "tracking", not to "spec".
    if (std::string(f.key).rfind("ff_", 0) == 0) continue;
    EXPECT_TRUE(same(get_field(f, finite), get_field(f, back))) << f.key;
  }
  EXPECT_FALSE(back.tune_filter);
  // The special values: +inf where null means none, NaN where null means automatic, 0 where it means 0.
  TuneSpec special;
  for (const SpecField& f : spec_fields()) {
    if (!f.json) continue;
    if (f.null_means == NullMeans::kInfinity) set_field(f, special, TuneSpec::kInf);
    if (f.null_means == NullMeans::kAutomatic) set_field(f, special, TuneSpec::kNaN);
    if (f.null_means == NullMeans::kZero) set_field(f, special, 0.0);
  }
  const nlohmann::json written = io::spec_to_json(special);
  for (const SpecField& f : spec_fields())
    if (f.json && f.null_means != NullMeans::kRejected && f.null_means != NullMeans::kZero) {
      EXPECT_TRUE(written[f.key].is_null()) << f.key;
    }
  back = io::parse_tune_spec_json(io::dump_json(written), "gains.json");
  expect_rows_equal(special, back, true, "special values");
}

// The spec from one flag (tune's flags, parsed in process) and from spec.json's key of the same row.
TuneSpec from_flag(const std::vector<std::string>& args) {
  CLI::App app;
  cli::TuneFlags flags;
  cli::add_tune_flags(app, flags);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  app.parse(reversed);
  return cli::build_spec(flags, false);
}

TEST(TuneFields, EachFlagAndItsJsonKeySetTheSameMember) {
  const std::string profile = "trapezoid:distance=1,velocity=10,acceleration=100";
  int flags = 0;
  for (const SpecField& f : spec_fields()) {
    if (f.flag == nullptr) continue;
    ++flags;
    const double x = inside(f);
    std::vector<std::string> args{std::string(f.flag) + "=" + json_number(x)};
    TuneSpec base;
    if (std::string(f.key) == "max_tracking_error") {  // needs a move to track
      args.push_back("--reference=" + profile);
      base.reference = io::parse_motion_profile(profile);
    }
    const TuneSpec by_flag = from_flag(args);
    const TuneSpec by_key =
        io::parse_tune_spec_json("{\"" + std::string(f.key) + "\": " + json_number(x) + "}", "spec.json", base);
    EXPECT_TRUE(same(get_field(f, by_flag), x)) << f.flag;
    expect_rows_equal(by_flag, by_key, false, f.flag);
  }
  EXPECT_GE(flags, 20);
}

TEST(TuneFields, AFlagOutsideItsDomainIsRefusedNamingTheFlagAndTheField) {
  for (const SpecField& f : spec_fields()) {
    if (f.flag == nullptr || std::isnan(outside(f))) continue;
    const double x = outside(f);
    try {
      from_flag({std::string(f.flag) + "=" + json_number(x)});
      ADD_FAILURE() << f.flag << " " << x << " passed";
    } catch (const InvalidArgument& e) {
      EXPECT_EQ(std::string(e.what()), std::string(f.flag) + ": " + f.key + " " + field_problem(f, x)) << x;
    }
  }
}

TEST(TuneFields, FlagHelpCarriesUnitDomainAndDefault) {
  CLI::App app;
  cli::TuneFlags flags;
  cli::add_tune_flags(app, flags);
  const std::string help = app.help();
  for (const SpecField& f : spec_fields())
    if (f.flag != nullptr) {
      EXPECT_NE(help.find(std::string(f.help) + " " + field_help(f)), std::string::npos) << f.flag;
    }
  EXPECT_NE(help.find("controller sample time [s], finite and > 0 (default 0.001)"), std::string::npos) << help;
}

}  // namespace
}  // namespace motortune
