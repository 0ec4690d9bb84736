// Whole-row classification from the packed inside bits (chunk_grid.glsl Signs), shared by classify.comp
// and compact.comp. Bit i of every mask is surface sample (or cell) i of row (j, k).
struct RowBits {
    uint w00, w10, w01, w11;  // inside bits of rows (j, k), (j+1, k), (j, k+1), (j+1, k+1)
    uint ex, ey, ez;  // samples whose forward x / y / z edge the surface crosses
    uint cells;  // cells that are neither all inside nor all outside: exactly those with triangles
};

RowBits row_bits(uint chunk, uint row) {
    const uint ROW_BITS = (1u << SAMPLES) - 1u;  // samples 0..16
    const uint CELL_BITS = (1u << CELLS) - 1u;  // cells 0..15
    int j = int(row % SAMPLES), k = int(row / SAMPLES);
    RowBits r;
    r.w00 = sign_row(chunk, j, k) >> 1u;
    r.w10 = sign_row(chunk, j + 1, k) >> 1u;  // j + 1 = 17 reads the apron: safe, masked below
    r.w01 = sign_row(chunk, j, k + 1) >> 1u;
    r.w11 = sign_row(chunk, j + 1, k + 1) >> 1u;
    bool has_y = j < int(CELLS), has_z = k < int(CELLS);
    r.ex = (r.w00 ^ (r.w00 >> 1u)) & CELL_BITS;
    r.ey = has_y ? (r.w00 ^ r.w10) & ROW_BITS : 0u;
    r.ez = has_z ? (r.w00 ^ r.w01) & ROW_BITS : 0u;
    uint all_in = r.w00 & r.w10 & r.w01 & r.w11, any_in = r.w00 | r.w10 | r.w01 | r.w11;
    uint uniform_cells = (all_in & (all_in >> 1u)) | ~(any_in | (any_in >> 1u));
    r.cells = has_y && has_z ? ~uniform_cells & CELL_BITS : 0u;
    return r;
}

uint sample_edges(RowBits r, uint i) {
    return ((r.ex >> i) & 1u) | (((r.ey >> i) & 1u) << 1u) | (((r.ez >> i) & 1u) << 2u);
}

uint cell_bits_config(RowBits r, uint i) {  // corner order of gpu/mc_tables.py CORNERS
    return ((r.w00 >> i) & 1u) | ((r.w00 >> i) & 2u) | (((r.w10 >> i) & 2u) << 1u)
         | (((r.w10 >> i) & 1u) << 3u) | (((r.w01 >> i) & 1u) << 4u) | (((r.w01 >> i) & 2u) << 4u)
         | (((r.w11 >> i) & 2u) << 5u) | (((r.w11 >> i) & 1u) << 7u);
}
