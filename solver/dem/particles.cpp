#include "solver/dem/particles.hpp"

namespace ibdem::dem {

std::string body_name(int body) {
  if (!is_wall(body)) return std::to_string(body);
  switch (wall_of(body)) {
    case Wall::left: return "wall_left";
    case Wall::right: return "wall_right";
    case Wall::bottom: return "wall_bottom";
    case Wall::top: return "wall_top";
  }
  return "wall_unknown";
}

}  // namespace ibdem::dem
