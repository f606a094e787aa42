// hofa_allocate computed in float, as the C target's --precision float embeds it
// (allocation_in_float.cc includes hofa/numerics/allocation.h with HOFA_REAL float).
#pragma once

int allocate_in_float(int r, int uz1, const float* P, const float* lower, const float* upper, const float* command,
                      float* applied, float* uz);
