// `ogmsim version`: provenance as JSON (the same record every output carries).
#include <iostream>

#include "apps/command.hpp"
#include "pipeline/provenance.hpp"

namespace ogm::app {
namespace {
const bool registered = registerCommand(
    {"version", "Print the provenance record (JSON) that every output carries", 1000, [](CLI::App&) -> Runner {
       return [] {
         std::cout << pipeline::provenance().dump(2) << "\n";
         return 0;
       };
     }});
}  // namespace
}  // namespace ogm::app
