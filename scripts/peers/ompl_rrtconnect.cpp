// C++ OMPL RRTConnect on smoothpath's own planning grid and start/goal pairs, for the
// side-by-side benchmark of scripts/peers.py. Reads the PGM that `smoothpath bench plan
// --grid-out` writes (0 = blocked, image row 0 at the top, "# resolution R origin X Y")
// and a pairs file of "sx sy gx gy" lines in metres; plans every pair `repeat` times and
// prints one JSON object: OMPL's own solve times (getLastPlanComputationTime), µs.
//
// Validity: a state is valid when its cell is free and inside the map; motions are checked
// by OMPL's DiscreteMotionValidator every half cell (the resolution is a fraction of the
// space's maximum extent, so it is set to 0.5 cell / extent). smoothpath checks every cell
// a segment crosses exactly, so OMPL's check is the looser of the two.
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/config.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Time.h>

#include "grid.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

int main(int argc, char** argv) {
    Grid g;
    auto pairs = load_inputs(argc, argv, 4, "GRID.pgm PAIRS.txt REPEAT [RANGE_M] [TIME_S]", g);
    int repeat = std::atoi(argv[3]);
    double range = argc > 4 ? std::atof(argv[4]) : 0.4;
    double limit = argc > 5 ? std::atof(argv[5]) : 1.0;

    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(1);
    auto space = std::make_shared<ob::RealVectorStateSpace>(2);
    space->setBounds(map_bounds(g));
    og::SimpleSetup ss(space);
    ss.setStateValidityChecker([&g](const ob::State* s) {
        const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
        return !g.blocked(v->values[0], v->values[1]);
    });
    ss.getSpaceInformation()->setStateValidityCheckingResolution(0.5 * g.res /
                                                                 space->getMaximumExtent());
    auto planner = std::make_shared<og::RRTConnect>(ss.getSpaceInformation());
    planner->setRange(range);
    ss.setPlanner(planner);

    std::vector<double> times;
    long solved = 0, failed = 0;
    for (int r = 0; r < repeat; ++r) {
        for (const auto& p : pairs) {
            ob::ScopedState<> start(space), goal(space);
            start[0] = p[0];
            start[1] = p[1];
            goal[0] = p[2];
            goal[1] = p[3];
            ss.clear();
            ss.setStartAndGoalStates(start, goal);
            // A clock test per iteration, not the thread of solve(double): starting that
            // thread costs more than most of these plans (smoothpath reads its clock every
            // 16 iterations).
            auto deadline = ompl::time::now() + ompl::time::seconds(limit);
            ob::PlannerTerminationCondition ptc([deadline] { return ompl::time::now() > deadline; });
            ob::PlannerStatus st = ss.solve(ptc);
            if (st == ob::PlannerStatus::EXACT_SOLUTION) {
                ++solved;
                times.push_back(ss.getLastPlanComputationTime() * 1e6);
            } else {
                ++failed;
            }
        }
    }
    std::printf("{\"peer\": \"OMPL %d.%d.%d RRTConnect\", \"range\": %g, \"pairs\": %zu, \"repeat\": %d, "
                "\"solved\": %ld, \"failed\": %ld, \"times_us\": [",
                OMPL_MAJOR_VERSION, OMPL_MINOR_VERSION, OMPL_PATCH_VERSION, range, pairs.size(), repeat, solved, failed);
    for (size_t k = 0; k < times.size(); ++k) std::printf("%s%.3f", k ? "," : "", times[k]);
    std::printf("]}\n");
    return 0;
}
