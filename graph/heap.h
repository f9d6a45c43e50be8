// scaffold — graph engine. SPDX-License-Identifier: MIT
// The heap as scaffold's processes want it: `scaffold` itself, and the picture reader it starts.
#pragma once

namespace scaffold::graph {

// Every page a process touches for the first time costs a fault, and on the reference machine (a
// virtual machine) a 4 KiB fault costs some 10 us: a sketch-edit rerun at 100K vertices touches
// some 90 MB and spent over half its 0.4 s faulting (22,000 faults), and the picture reader,
// decoding a sketch of 1,400 x 2,940 pixels to floats, half a second. So big blocks come from
// the heap and stay there when freed (so that the next one reuses memory already paged in), and
// the heap is grown once, by more than a run needs, that range asking for transparent huge pages
// (2 MiB a fault), then freed: with the trim threshold above it, malloc keeps it and carves every
// later block from it, all threads from the one arena. The rerun then takes some 1,000 faults and
// 0.22 s. Where the kernel gives no huge pages, or the reservation fails, nothing changes. The
// reservation is address space, not memory, but a kernel that accounts strictly
// (vm.overcommit_memory = 2) counts it: it is kept to a sixteenth of the machine's memory,
// 768 MiB at most. Called first thing in main.
void keep_heap_in_huge_pages();

}  // namespace scaffold::graph
