// The installed name of hofa/base/output_file.h (the runtime's headers lie by role: docs/architecture.md).
#pragma once

#include "hofa/base/output_file.h"
