#include "program_cache.h"

namespace vxp {

const ShaderProgram& ProgramCache::get(const std::vector<std::string>& stages,
                                       const std::vector<std::string>& defines) {
  auto& program = programs_[{stages, defines}];
  if (!program) program = std::make_unique<ShaderProgram>(stages, defines);
  return *program;
}

}  // namespace vxp
