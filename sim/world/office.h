// The built-in office: a furnished room built procedurally from a few options and a seed.
//
// The room spans x in [-width/2, width/2], y in [-depth/2, depth/2], z in [0, height] (z up,
// floor at z = 0). Desks stand in rows in the back half (towards +y), each with a monitor, a
// keyboard, a mouse and a chair in front (towards -y); a walkway of at least 1.2 m runs all around the
// desks and chairs and stays free of furniture, so that people can walk there. Along the walls: a
// book shelf on the north wall (y = +depth/2) between two posters, a second shelf, a door and a plant
// on the west wall, cardboard boxes and a whiteboard on the east wall, posters on the south wall,
// ceiling lights above the desks. A camera at about (0, -1.8, 1.3) looking towards +y sees the desks,
// monitors, chairs, the shelf and posters.
//
// Every piece of furniture is one Object (class names: floor, ceiling, wall, desk, monitor, keyboard,
// mouse, chair, shelf, box, poster, whiteboard, door, plant, lamp) with one Surface per material;
// names are unique ("wall_north", "desk_1", "monitor_2", "poster_3", ...). Instance ids are left 0
// for the world builder. Textures and small placement variations follow the seed: the same options
// give bit-identical meshes and textures.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/world/world.h"

namespace doe::sim {

struct OfficeOptions {
  double width = 6.0;   // room extent along x (m), 4..30
  double depth = 5.0;   // room extent along y (m), 4..30
  double height = 2.8;  // room height (m), 2.3..6
  int desks = 2;        // number of desks, 0..6 (up to 3 in a row; 4..6 as two rows back to back)
  uint64_t seed = 1;    // textures and placement variations
  double detail = 1.0;  // tessellation multiplier (0.25..4): triangles grow about as detail^2
  // Throws InputError naming the field and value; also when the desks and their walkways do not fit
  // into the room (the message says which room size they need).
  void Check() const;
};

// Where BuildOffice puts the desks and the walkway around them (x, y in metres, world frame).
struct OfficeLayout {
  Eigen::AlignedBox2d desk_area;           // footprint of all desks and chairs; empty when desks = 0
  Eigen::AlignedBox2d walkway;             // desk_area grown by walkway_width: free of furniture below
                                           // walkway_height outside desk_area; empty when desks = 0
  double walkway_width = 1.25;             // >= 1.2 m
  double walkway_height = 2.2;             // clear height of the walkway (m)
  std::vector<Eigen::Vector2d> walk_loop;  // corners of a closed loop along the walkway's middle,
                                           // counter-clockwise seen from above; empty when desks = 0
};

// The smallest room (width along x, depth along y, metres) that holds `desks` desks (0..6) with their
// chairs and walkways; OfficeOptions::Check refuses a smaller one. 4 x 4 (the smallest office) for no desk.
Eigen::Vector2d OfficeRoomForDesks(int desks);

// The layout BuildOffice uses for these options (checks them first).
OfficeLayout PlanOffice(const OfficeOptions& options);

// Builds the office's objects (checks the options first). About 100k triangles at detail 1.
std::vector<Object> BuildOffice(const OfficeOptions& options);

}  // namespace doe::sim
