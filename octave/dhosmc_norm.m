function V = dhosmc_norm (P, Y)
  % V = dhosmc_norm (P, Y): the homogeneous norm V(y) of eq. (Q) for the ILF matrix P.
  % Y is an n-vector (V is a scalar) or an m-by-n matrix with one point per row (V is m-by-1).
  V = dhosmc_mex ('norm', P, Y);
end
