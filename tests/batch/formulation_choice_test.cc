// --formulation auto (batch/formulation_choice.h): each rule of the choice,
// its order, the boundary of "fewer than half", and the reason's words.
#include "batch/formulation_choice.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace radreg {
namespace {

using ::testing::HasSubstr;

ValidationReport Counts(long plots, long unpaired) {
  ValidationReport v;
  v.plots = plots;
  v.plots_unpaired = unpaired;
  v.plots_per_radar = {{"R1", plots / 2}, {"R2", plots - plots / 2}};
  return v;
}

Sensors TwoRadars() {
  Sensors s;
  s.radars.resize(2);
  s.radars[0].id = "R1";
  s.radars[1].id = "R2";
  return s;
}

TEST(FormulationChoice, SimultaneousScansGiveMl) {
  const FormulationChoice c = ChooseFormulation(Counts(400, 0), TwoRadars(), false);
  EXPECT_EQ(c.formulation, Formulation::kMl);
  EXPECT_THAT(c.reason, HasSubstr("chosen from the data"));
  EXPECT_THAT(c.reason, HasSubstr("400 of 400 plots (100%) are in simultaneous groups"));
  EXPECT_THAT(c.reason, HasSubstr("no reference file and no clock offset free"));
}

TEST(FormulationChoice, FewerThanHalfSimultaneousGiveTrajectory) {
  // Exactly half: still ML; one plot fewer: trajectory.
  EXPECT_EQ(ChooseFormulation(Counts(672, 336), TwoRadars(), false).formulation, Formulation::kMl);
  const FormulationChoice c = ChooseFormulation(Counts(672, 337), TwoRadars(), false);
  EXPECT_EQ(c.formulation, Formulation::kTrajectory);
  EXPECT_THAT(c.reason, HasSubstr("only 335 of 672 plots (50%) are in simultaneous groups"));
  EXPECT_THAT(c.reason, HasSubstr("fewer than half"));
  const FormulationChoice few = ChooseFormulation(Counts(672, 660), TwoRadars(), false);
  EXPECT_EQ(few.formulation, Formulation::kTrajectory);
  EXPECT_THAT(few.reason, HasSubstr("12 of 672 plots (2%)"));
}

TEST(FormulationChoice, AFreeClockOffsetGivesTrajectory) {
  Sensors s = TwoRadars();
  s.radars[1].time_offset_estimated = true;
  const FormulationChoice c = ChooseFormulation(Counts(400, 0), s, false);
  EXPECT_EQ(c.formulation, Formulation::kTrajectory);
  EXPECT_THAT(c.reason, HasSubstr("clock offset time_offset_s of R2 is free"));
  // A radar without plots does not count.
  Sensors absent = TwoRadars();
  absent.radars.resize(3);
  absent.radars[2].id = "R3";
  absent.radars[2].time_offset_estimated = true;
  EXPECT_EQ(ChooseFormulation(Counts(400, 0), absent, false).formulation, Formulation::kMl);
}

TEST(FormulationChoice, AReferenceFileGivesTrajectoryFirst) {
  Sensors s = TwoRadars();
  s.radars[0].time_offset_estimated = true;
  const FormulationChoice c = ChooseFormulation(Counts(400, 0), s, true);
  EXPECT_EQ(c.formulation, Formulation::kTrajectory);
  EXPECT_THAT(c.reason, HasSubstr("a reference file is given"));
  EXPECT_THAT(c.reason, HasSubstr("400 of 400 plots"));
}

TEST(FormulationChoice, ExplicitSaysSo) {
  for (Formulation f : {Formulation::kMl, Formulation::kPairwise, Formulation::kTrajectory}) {
    const FormulationChoice c = ExplicitFormulation(f);
    EXPECT_EQ(c.formulation, f);
    EXPECT_EQ(c.reason, std::string("chosen by --formulation ") + FormulationName(f));
  }
}

}  // namespace
}  // namespace radreg
