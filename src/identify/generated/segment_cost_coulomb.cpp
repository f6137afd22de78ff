// The shooting fit's cost functions for friction model "coulomb" (segment_cost.hpp): one instantiation per
// translation unit, so that the four compile in parallel.
#include "../segment_cost.hpp"

namespace motortune::identification {
template void add_segment_costs<FrictionModel::kCoulomb>(ceres::Problem&, const ShootingProblem&, const SubstepPlan&,
                                                    double*, std::vector<double>&);
}  // namespace motortune::identification
