#include "src/core/tracer_factory.hpp"

#include <stdexcept>
#include <string>

#include "src/core/dasrm.hpp"
#if defined(MBEMU_HAVE_EMBREE)
#include "src/core/embree_tracer.hpp"
#endif
#include "src/core/fixed_step.hpp"
#include "src/core/hasrm.hpp"

namespace mbemu::core {

std::unique_ptr<Tracer> make_tracer(std::string_view method,
                                    std::shared_ptr<const HeightField> field) {
  if (!field) throw std::invalid_argument("make_tracer: null height field");
  if (method == "hasrm") return std::make_unique<HasrmTracer>(std::move(field));
  if (method == "dasrm") return std::make_unique<DasrmTracer>(std::move(field));
  if (method == "bvh") return std::make_unique<FixedStepBvhTracer>(std::move(field));
#if defined(MBEMU_HAVE_EMBREE)
  if (method == "embree") return std::make_unique<EmbreeTracer>(std::move(field));
#endif
  throw std::invalid_argument("unknown tracing method '" + std::string(method) + "' (expected " +
                              tracer_method_list() + ")");
}

std::string tracer_method_list() {
  std::string valid;
  for (std::string_view m : kTracerMethods) valid += (valid.empty() ? "" : ", ") + std::string(m);
  return valid;
}

}  // namespace mbemu::core
