// What the C++ peers of scripts/peers.py share: smoothpath's grid PGM (0 = blocked, image
// row 0 at the top, a "# resolution R origin X Y" comment, as `bench plan --grid-out` and
// peers.py write it) and the pairs file ("sx sy gx gy" lines, metres).
#pragma once

#include <ompl/base/spaces/RealVectorBounds.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

struct Grid {
    int w = 0, h = 0;
    double res = 0, ox = 0, oy = 0;
    std::vector<unsigned char> px;  // image rows, row 0 at the top
    // Whether cell (i, j) (column, row counted from the bottom) is blocked; a cell
    // outside the map answers `outside`.
    bool cell_blocked(int i, int j, bool outside) const {
        if (i < 0 || j < 0 || i >= w || j >= h) return outside;
        return px[(size_t)(h - 1 - j) * w + i] == 0;
    }
    // Whether the cell holding the point (x, y) is blocked; outside the map it is.
    bool blocked(double x, double y) const {
        double u = (x - ox) / res, v = (y - oy) / res;
        if (!(u >= 0 && v >= 0 && u < w && v < h)) return true;
        return cell_blocked((int)std::floor(u), (int)std::floor(v), true);
    }
};

inline bool read_pgm(const char* path, Grid& g) {
    std::ifstream f(path, std::ios::binary);
    std::string magic, line;
    if (!(f >> magic) || magic != "P5") return false;
    f.get();
    std::vector<long> nums;
    while (nums.size() < 3 && std::getline(f, line)) {
        if (!line.empty() && line[0] == '#') {
            std::istringstream c(line.substr(1));
            std::string k1, k2;
            c >> k1 >> g.res >> k2 >> g.ox >> g.oy;
            continue;
        }
        std::istringstream s(line);
        long v;
        while (s >> v) nums.push_back(v);
    }
    if (nums.size() < 3 || g.res <= 0) return false;
    g.w = (int)nums[0];
    g.h = (int)nums[1];
    g.px.resize((size_t)g.w * g.h);
    f.read((char*)g.px.data(), (std::streamsize)g.px.size());
    return (size_t)f.gcount() == g.px.size();
}

// Start/goal pairs, one "sx sy gx gy" line each.
inline std::vector<std::vector<double>> read_pairs(const char* path) {
    std::ifstream pf(path);
    std::vector<std::vector<double>> pairs;
    double a, b, c, d;
    while (pf >> a >> b >> c >> d) pairs.push_back({a, b, c, d});
    return pairs;
}

// A peer's inputs: the grid (argv[1]) and the pairs (argv[2]). Exits 2 when fewer than
// `need` arguments are given (printing `usage`), 1 when the grid cannot be read.
inline std::vector<std::vector<double>> load_inputs(int argc, char** argv, int need,
                                                    const char* usage, Grid& g) {
    if (argc < need) {
        std::fprintf(stderr, "usage: %s %s\n", argv[0], usage);
        std::exit(2);
    }
    if (!read_pgm(argv[1], g)) {
        std::fprintf(stderr, "%s: not a smoothpath grid PGM\n", argv[1]);
        std::exit(1);
    }
    return read_pairs(argv[2]);
}

// The map's extent as the bounds of OMPL's (x, y).
inline ompl::base::RealVectorBounds map_bounds(const Grid& g) {
    ompl::base::RealVectorBounds bounds(2);
    bounds.setLow(0, g.ox);
    bounds.setHigh(0, g.ox + g.w * g.res);
    bounds.setLow(1, g.oy);
    bounds.setHigh(1, g.oy + g.h * g.res);
    return bounds;
}
