#pragma once
// The two mazes of seed §4.6.1 (Figure 4.5 is not available, so these are our
// designs with the seed's sizes and wall counts). The same text is shipped as
// examples/mazes/maze4.txt and maze11.txt; a test keeps them identical.

#include <string_view>

namespace sera::models {

// 4x4, 4 walls, 12 free cells; S upper-left, G lower-right. Two shortest
// paths of 6 moves (down the left column or along the top and down column 2);
// the cell (1,3) is a dead end off the second one, and the wall (0,3) makes
// the top row a trap for an east-bound robot.
inline constexpr std::string_view kMaze4Text =
    "S..#\n"
    ".#..\n"
    ".#.#\n"
    "...G\n";

// 11x11, 43 walls, 78 free cells; S upper-left, G lower-right. Shortest path
// 24 moves, two of them (down column 0, or along row 0 and down column 2,
// around the walls (1,1)-(3,1)), then zig-zagging down through (5,2), along
// row 8 and down through (9,4) to the bottom row, east to G. The right part
// (41 cells in columns 4-10 above the bottom row) is a region with loops and
// four dead ends, (0,10), (2,7), (3,4) and (3,8), entered only from the
// bottom row through (9,6), (9,8) and (9,10), and (10,2) is a dead end beside
// the route; a robot that turns wrong can be recovered a few cells back
// instead of being reset to the start.
inline constexpr std::string_view kMaze11Text =
    "S...#......\n"
    ".#..#.###.#\n"
    ".#..#...#..\n"
    ".#.#.#.#.#.\n"
    "...#...#...\n"
    "##.#.###.##\n"
    "...#...#...\n"
    ".#####.#.#.\n"
    ".....#...#.\n"
    ".###.#.#.#.\n"
    "...#......G\n";

}  // namespace sera::models
