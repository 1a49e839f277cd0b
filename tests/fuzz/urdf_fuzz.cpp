// Fuzz target: the URDF loader with the safehands: extensions. The input is a URDF document;
// meshes resolve against the project's model folder (so the corpus's real files load). A URDF
// the loader accepts must compile into a Model, and that model must take a physics step with
// contacts; a refused one must be refused with a ModelError (UrdfError is one), never anything
// else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "constraint/step.hpp"
#include "robots/urdf_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace safehands;
  const std::string xml(reinterpret_cast<const char*>(data), size);
  Model model;
  try {
    ModelBuilder builder;
    add_urdf_string(builder, xml, "fuzz.urdf", SAFEHANDS_MODELS);
    model = builder.compile();
  } catch (const ModelError&) {
    return 0;
  }
  ContactModel contacts(model);
  Data<double> d(model, 1);
  ContactData c(model, contacts, 1);
  step(model, contacts, d, c);
  return 0;
}
