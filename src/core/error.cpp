#include "decant/core/error.hpp"

namespace decant {

InvalidArgument::InvalidArgument(const std::string& argument, const std::string& reason)
    : Error("argument '" + argument + "': " + reason), argument_(argument) {}

}  // namespace decant
