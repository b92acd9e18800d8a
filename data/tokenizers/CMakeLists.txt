# meshlm_tokenizers: one interface (tokenizer.hpp), one file per method, the
# registry by name.
add_library(meshlm_tokenizers
  tokenizer.cpp
  adjacent_strips.cpp
  strip_codec.cpp
  naive.cpp
  unsort.cpp
  amt.cpp
  amt_swap.cpp
  polygen_amt.cpp
  bpt.cpp
  cut_border.cpp
  edgebreaker.cpp
)
target_link_libraries(meshlm_tokenizers PUBLIC meshlm_mesh)
