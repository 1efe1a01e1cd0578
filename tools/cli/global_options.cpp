// GlobalOptions (command.h): in the front end and in the pipeline module, whose commands read it too.
#include "command.h"
#include "tools/common/progress.h"

namespace vxp::cli {

bool GlobalOptions::show_progress() const { return !quiet && !json && Progress::stderr_is_terminal(); }

}  // namespace vxp::cli
