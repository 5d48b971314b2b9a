// C++ OMPL RRTConnect over SE2StateSpace, the peer of smoothpath's safety pipeline in
// scripts/peers.py: the 0.5 m x 0.3 m rectangle (centred on the rotation point) planned
// against the map's own obstacle cells, every state keeping REQUIRED metres from every
// blocked cell and from the map's edge, as the safety pipeline's plans must (D_s +
// tracking tolerance). Reads a PGM of the uninflated map (0 = blocked, image row 0 at the
// top, "# resolution R origin X Y") and "sx sy gx gy" pairs in metres; the start and goal
// headings are free (any heading that keeps the requirement, searched on a 1-degree
// lattice, as a goal region would be), and prints OMPL's time to its first solution
// (unsmoothed, unverified), in microseconds, as JSON.
//
// Exactness: the clearance of a pose is the exact distance from the rectangle to each
// blocked cell's square (two disjoint convex polygons: the least vertex-to-polygon
// distance of either), so a state is valid exactly when our checker says it keeps the
// requirement. Motions are checked by OMPL's DiscreteMotionValidator every STEP metres of
// OMPL's SE(2) distance (translation plus 0.5 x rotation by SE2StateSpace's weights):
// sampled, where smoothpath proves its motions between samples.
#include <ompl/config.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>
#include <ompl/util/Time.h>

#include "grid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

static const double HALF_L = 0.25, HALF_W = 0.15;

struct Checker {
    const Grid& g;
    double required;
    // Whether the rectangle at (x, y, th) keeps `required` from every blocked cell and
    // from the map's edge.
    bool valid(double x, double y, double th) const {
        double c = std::cos(th), s = std::sin(th);
        double cx[4], cy[4];
        const double sx[4] = {1, -1, -1, 1}, sy[4] = {1, 1, -1, -1};
        double lox = 1e300, hix = -1e300, loy = 1e300, hiy = -1e300;
        for (int k = 0; k < 4; ++k) {
            cx[k] = x + c * sx[k] * HALF_L - s * sy[k] * HALF_W;
            cy[k] = y + s * sx[k] * HALF_L + c * sy[k] * HALF_W;
            lox = std::min(lox, cx[k]);
            hix = std::max(hix, cx[k]);
            loy = std::min(loy, cy[k]);
            hiy = std::max(hiy, cy[k]);
        }
        // The map's edge: every corner at least `required` inside.
        double x0 = g.ox, y0 = g.oy, x1 = g.ox + g.w * g.res, y1 = g.oy + g.h * g.res;
        if (lox - x0 < required || x1 - hix < required || loy - y0 < required ||
            y1 - hiy < required)
            return false;
        double r2 = required * required;
        int i0 = (int)std::floor((lox - required - g.ox) / g.res);
        int i1 = (int)std::floor((hix + required - g.ox) / g.res);
        int j0 = (int)std::floor((loy - required - g.oy) / g.res);
        int j1 = (int)std::floor((hiy + required - g.oy) / g.res);
        double h = 0.5 * g.res;
        for (int j = j0; j <= j1; ++j) {
            for (int i = i0; i <= i1; ++i) {
                if (!g.cell_blocked(i, j, false)) continue;  // the edge is measured apart
                double mx = g.ox + (i + 0.5) * g.res, my = g.oy + (j + 0.5) * g.res;
                // Rectangle corners to the cell's square.
                for (int k = 0; k < 4; ++k) {
                    double dx = std::max(std::fabs(cx[k] - mx) - h, 0.0);
                    double dy = std::max(std::fabs(cy[k] - my) - h, 0.0);
                    if (dx * dx + dy * dy < r2) return false;
                }
                // The cell's corners to the rectangle, in the rectangle's frame.
                for (int k = 0; k < 4; ++k) {
                    double px = mx + sx[k] * h - x, py = my + sy[k] * h - y;
                    double u = c * px + s * py, v = -s * px + c * py;
                    double du = std::max(std::fabs(u) - HALF_L, 0.0);
                    double dv = std::max(std::fabs(v) - HALF_W, 0.0);
                    if (du * du + dv * dv < r2) return false;
                }
            }
        }
        return true;
    }
};

int main(int argc, char** argv) {
    Grid g;
    auto pairs =
        load_inputs(argc, argv, 6, "MAP.pgm PAIRS.txt REQUIRED_M TIME_S RANGE_M [STEP_M]", g);
    double required = std::atof(argv[3]), limit = std::atof(argv[4]), range = std::atof(argv[5]);
    double step = argc > 6 ? std::atof(argv[6]) : 0.01;

    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    ompl::RNG::setSeed(1);
    auto space = std::make_shared<ob::SE2StateSpace>();
    space->setBounds(map_bounds(g));
    og::SimpleSetup ss(space);
    Checker ck{g, required};
    ss.setStateValidityChecker([&ck](const ob::State* s) {
        const auto* v = s->as<ob::SE2StateSpace::StateType>();
        return ck.valid(v->getX(), v->getY(), v->getYaw());
    });
    ss.getSpaceInformation()->setStateValidityCheckingResolution(step /
                                                                 space->getMaximumExtent());
    auto planner = std::make_shared<og::RRTConnect>(ss.getSpaceInformation());
    planner->setRange(range);
    ss.setPlanner(planner);
    ss.setup();

    // The headings an end may take: every degree that keeps the requirement.
    auto headings = [&ck](double x, double y) {
        std::vector<double> out;
        for (int k = 0; k < 360; ++k) {
            double th = -M_PI + k * M_PI / 180.0;
            if (ck.valid(x, y, th)) out.push_back(th);
        }
        return out;
    };
    std::vector<double> times;
    long solved = 0, failed = 0, blocked = 0;
    for (const auto& p : pairs) {
        auto start = ompl::time::now();
        auto hs = headings(p[0], p[1]), hg = headings(p[2], p[3]);
        if (hs.empty() || hg.empty()) {
            ++blocked;
            continue;
        }
        ss.clear();
        ss.getProblemDefinition()->clearStartStates();
        for (double th : hs) {
            ob::ScopedState<ob::SE2StateSpace> st(space);
            st->setXY(p[0], p[1]);
            st->setYaw(th);
            ss.addStartState(st);
        }
        auto goal = std::make_shared<ob::GoalStates>(ss.getSpaceInformation());
        for (double th : hg) {
            ob::ScopedState<ob::SE2StateSpace> st(space);
            st->setXY(p[2], p[3]);
            st->setYaw(th);
            goal->addState(st);
        }
        ss.setGoal(goal);
        auto deadline = start + ompl::time::seconds(limit);
        ob::PlannerTerminationCondition ptc([deadline] { return ompl::time::now() > deadline; });
        ob::PlannerStatus st = ss.solve(ptc);
        double us = ompl::time::seconds(ompl::time::now() - start) * 1e6;
        if (st == ob::PlannerStatus::EXACT_SOLUTION) {
            ++solved;
            times.push_back(us);
        } else {
            ++failed;
        }
    }
    std::printf("{\"peer\": \"OMPL %d.%d.%d RRTConnect over SE2StateSpace\", \"range\": %g, "
                "\"required\": %g, \"step\": %g, \"pairs\": %zu, \"solved\": %ld, "
                "\"failed\": %ld, \"ends_blocked\": %ld, \"times_us\": [",
                OMPL_MAJOR_VERSION, OMPL_MINOR_VERSION, OMPL_PATCH_VERSION, range, required, step, pairs.size(), solved, failed, blocked);
    for (size_t k = 0; k < times.size(); ++k) std::printf("%s%.3f", k ? "," : "", times[k]);
    std::printf("]}\n");
    return 0;
}
