# Equivalent mutants: surviving mutants of tools/mutation_test.py that no test can kill, because the
# change does not alter anything the function returns, raises or writes (for every valid input).
# One entry per surviving mutant. tools/mutation_test.py matches an entry to a survivor by module,
# function and the changed source lines (original -> mutated, whitespace-normalised); `mutant` is
# mutmut's name when the entry was written (its number shifts when the function is edited).
# An entry that matches no survivor is reported as stale (the mutant is now killed, or the code
# changed): remove or update it.
equivalents:

- module: spectra
  function: amplitude_spectrum
  mutant: seatvib.spectra.x_amplitude_spectrum__mutmut_9
  original: w = signal.windows.hann(n, sym=False)
  mutated: w = signal.windows.hann(n, sym=None)
  reason: scipy.signal.windows.hann treats any false sym (None as False) as the periodic window, the same array.

- module: spectra
  function: h1_frf
  mutant: seatvib.spectra.x_h1_frf__mutmut_23
  original: nperseg = int(2 ** np.floor(np.log2(max(8, min(n, 8 * fs)))))
  mutated: nperseg = int(2 ** np.floor(np.log2(max(9, min(n, 8 * fs)))))
  reason: 'floor(log2(max(9, x))) = floor(log2(max(8, x))) for every x: both are 3 for x < 9 and equal above, so
    the default segment is the same power of two.'

- module: spectra
  function: h1_frf
  mutant: seatvib.spectra.x_h1_frf__mutmut_46
  original: kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant", axis=axis)
  mutated: kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=None, detrend="constant", axis=axis)
  reason: scipy.signal.welch/csd take noverlap=None as nperseg // 2, the value passed.

- module: spectra
  function: h1_frf
  mutant: seatvib.spectra.x_h1_frf__mutmut_50
  original: kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant", axis=axis)
  mutated: kw = dict(fs=fs, nperseg=nperseg, noverlap=nperseg // 2, detrend="constant", axis=axis)
  reason: the default window of scipy.signal.welch/csd is the periodic Hann window, the one passed.

- module: spectra
  function: h1_frf
  mutant: seatvib.spectra.x_h1_frf__mutmut_52
  original: kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant", axis=axis)
  mutated: kw = dict(fs=fs, window="hann", nperseg=nperseg, detrend="constant", axis=axis)
  reason: scipy.signal.welch/csd default noverlap is nperseg // 2, the value passed.

- module: spectra
  function: h1_frf
  mutant: seatvib.spectra.x_h1_frf__mutmut_53
  original: kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant", axis=axis)
  mutated: kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, axis=axis)
  reason: the default detrend of scipy.signal.welch/csd is "constant", the value passed.

- module: spectra
  function: h1_frf
  mutant: seatvib.spectra.x_h1_frf__mutmut_57
  original: kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2, detrend="constant", axis=axis)
  mutated: kw = dict(fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg / 2, detrend="constant", axis=axis)
  reason: scipy converts noverlap with int(), and int(nperseg / 2) = nperseg // 2 for every positive nperseg.

- module: spectra
  function: h1_frf
  mutant: seatvib.spectra.x_h1_frf__mutmut_82
  original: 'with np.errstate(divide="ignore", invalid="ignore"):'
  mutated: 'with np.errstate(divide=None, invalid="ignore"):'
  reason: 'no division of a non-zero number by zero can occur: Pxx (or Pxx Pyy) is exactly 0 only when every windowed
    segment of x (or y) is exactly 0 at that line, and then Pxy is exactly 0 too, so only 0/0 (invalid, still ignored)
    arises and divide=''ignore'' never acts.'

- module: spectra
  function: h1_frf
  mutant: seatvib.spectra.x_h1_frf__mutmut_84
  original: 'with np.errstate(divide="ignore", invalid="ignore"):'
  mutated: 'with np.errstate(invalid="ignore"):'
  reason: 'no division of a non-zero number by zero can occur: Pxx (or Pxx Pyy) is exactly 0 only when every windowed
    segment of x (or y) is exactly 0 at that line, and then Pxy is exactly 0 too, so only 0/0 (invalid, still ignored)
    arises and divide=''ignore'' never acts.'

- module: spectra
  function: welch_psd
  mutant: seatvib.spectra.x_welch_psd__mutmut_20
  original: nperseg = int(2 ** np.floor(np.log2(max(8, min(n, 8 * fs)))))
  mutated: nperseg = int(2 ** np.floor(np.log2(max(9, min(n, 8 * fs)))))
  reason: 'floor(log2(max(9, x))) = floor(log2(max(8, x))) for every x: both are 3 for x < 9 and equal above, so
    the default segment is the same power of two.'

- module: spectra
  function: welch_psd
  mutant: seatvib.spectra.x_welch_psd__mutmut_37
  original: return signal.welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
  mutated: return signal.welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=None,
  reason: scipy.signal.welch takes noverlap=None as nperseg // 2, the value passed.

- module: spectra
  function: welch_psd
  mutant: seatvib.spectra.x_welch_psd__mutmut_43
  original: return signal.welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
  mutated: return signal.welch(x, fs=fs, nperseg=nperseg, noverlap=nperseg // 2,
  reason: the default window of scipy.signal.welch is the periodic Hann window, the one passed.

- module: spectra
  function: welch_psd
  mutant: seatvib.spectra.x_welch_psd__mutmut_45
  original:
  - return signal.welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
  - detrend=detrend, scaling="density", axis=axis)
  mutated: return signal.welch(x, fs=fs, window="hann", nperseg=nperseg, detrend=detrend, scaling="density", axis=axis)
  reason: scipy.signal.welch default noverlap is nperseg // 2, the value passed.

- module: spectra
  function: welch_psd
  mutant: seatvib.spectra.x_welch_psd__mutmut_47
  original: detrend=detrend, scaling="density", axis=axis)
  mutated: detrend=detrend, axis=axis)
  reason: the default scaling of scipy.signal.welch is "density", the value passed.

- module: spectra
  function: welch_psd
  mutant: seatvib.spectra.x_welch_psd__mutmut_51
  original: return signal.welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
  mutated: return signal.welch(x, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg / 2,
  reason: scipy converts noverlap with int(), and int(nperseg / 2) = nperseg // 2 for every positive nperseg.
- module: frf
  function: _frf_ldl
  mutant: seatvib.frf.x__frf_ldl__mutmut_33
  original: eta = np.array(np.broadcast_to(eta_in.astype(float), (N, L)))
  mutated: eta = np.array(np.broadcast_to(eta_in.astype(None), (N, L)))
  reason: ndarray.astype(None) is astype(float64), the same as astype(float).

- module: frf
  function: _frf_ldl
  mutant: seatvib.frf.x__frf_ldl__mutmut_69
  original: flag = np.zeros((F, Nv), dtype=bool)
  mutated: flag = np.zeros((F, Nv), dtype=None)
  reason: 'the growth flags are only read with flag.any(), np.nonzero and np.count_nonzero: a float64 array of 0.0/1.0
    (numba casts the kernel''s booleans) gives the same results as a bool array.'

- module: frf
  function: _frf_ldl
  mutant: seatvib.frf.x__frf_ldl__mutmut_71
  original: flag = np.zeros((F, Nv), dtype=bool)
  mutated: flag = np.zeros((F, Nv), )
  reason: 'the growth flags are only read with flag.any(), np.nonzero and np.count_nonzero: a float64 array of 0.0/1.0
    (numba casts the kernel''s booleans) gives the same results as a bool array.'

- module: frf
  function: body_frf
  mutant: seatvib.frf.x_body_frf__mutmut_22
  original: theta = np.atleast_2d(np.asarray(theta, dtype=float))
  mutated: theta = np.atleast_2d(np.asarray(theta, dtype=None))
  reason: theta is only used through its shape and through LumpedModel.split / matrices, which convert it with np.asarray(theta,
    dtype=float) themselves.

- module: frf
  function: body_frf
  mutant: seatvib.frf.x_body_frf__mutmut_24
  original: theta = np.atleast_2d(np.asarray(theta, dtype=float))
  mutated: theta = np.atleast_2d(np.asarray(theta, ))
  reason: theta is only used through its shape and through LumpedModel.split / matrices, which convert it with np.asarray(theta,
    dtype=float) themselves.

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_112
  original: ptr = np.zeros(n + 1, dtype=np.int64)
  mutated: ptr = np.zeros(n + 2, dtype=np.int64)
  reason: 'one extra trailing entry of ptr (0) is never read: the kernel and the plan use ptr[k], ptr[k + 1] for
    k < n only.'

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_15
  original: np.fill_diagonal(adj, False)
  mutated: np.fill_diagonal(adj, None)
  reason: fill_diagonal(adj, None) stores False (bool(None)) on the diagonal, the same as False.

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_172
  original: ptr=ptr, idx=idx, ent=ent, upd_ptr=np.array(up, dtype=np.int64),
  mutated: ptr=ptr, idx=idx, ent=ent, upd_ptr=np.array(up, dtype=None),
  reason: numpy's default integer for a list of Python ints is int64 (numpy >= 2 on every platform), and the list
    is never empty (it starts with 0).

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_174
  original: ptr=ptr, idx=idx, ent=ent, upd_ptr=np.array(up, dtype=np.int64),
  mutated: ptr=ptr, idx=idx, ent=ent, upd_ptr=np.array(up, ),
  reason: numpy's default integer for a list of Python ints is int64 (numpy >= 2 on every platform), and the list
    is never empty (it starts with 0).

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_18
  original: np.fill_diagonal(adj, False)
  mutated: np.fill_diagonal(adj, True)
  reason: a True diagonal adds 1 to every remaining node's degree (same argmin, same order), adds only already-present
    fill edges, is excluded from the strictly-lower neighbour lists, and leaves the seat reachability unchanged
    (a reached node reaching itself).

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_37
  original: order = np.array(order, dtype=np.int64)
  mutated: order = np.array(order, dtype=None)
  reason: numpy's default integer for a list of Python ints is int64 (numpy >= 2 on every platform), and the list
    is never empty (n >= 1 masses).

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_39
  original: order = np.array(order, dtype=np.int64)
  mutated: order = np.array(order, )
  reason: numpy's default integer for a list of Python ints is int64 (numpy >= 2 on every platform), and the list
    is never empty (n >= 1 masses).

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_42
  original: pos = np.empty(n, dtype=np.int64)
  mutated: pos = np.empty(n, dtype=None)
  reason: pos is computed and never read afterwards (a dead store), so its dtype does not matter.

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_44
  original: pos = np.empty(n, dtype=np.int64)
  mutated: pos = np.empty(n, )
  reason: pos is computed and never read afterwards (a dead store), so its dtype does not matter.

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_68
  original: rows = np.array([e[0] for e in entries], dtype=np.int64)
  mutated: rows = np.array([e[0] for e in entries], dtype=None)
  reason: numpy's default integer for a list of Python ints is int64 (numpy >= 2 on every platform), and the list
    is never empty (n >= 1 diagonal entries).

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_70
  original: rows = np.array([e[0] for e in entries], dtype=np.int64)
  mutated: rows = np.array([e[0] for e in entries], )
  reason: numpy's default integer for a list of Python ints is int64 (numpy >= 2 on every platform), and the list
    is never empty (n >= 1 diagonal entries).

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_74
  original: cols = np.array([e[1] for e in entries], dtype=np.int64)
  mutated: cols = np.array([e[1] for e in entries], dtype=None)
  reason: numpy's default integer for a list of Python ints is int64 (numpy >= 2 on every platform), and the list
    is never empty (n >= 1 diagonal entries).

- module: frf
  function: ldl_plan
  mutant: seatvib.frf.x_ldl_plan__mutmut_76
  original: cols = np.array([e[1] for e in entries], dtype=np.int64)
  mutated: cols = np.array([e[1] for e in entries], )
  reason: numpy's default integer for a list of Python ints is int64 (numpy >= 2 on every platform), and the list
    is never empty (n >= 1 diagonal entries).

- module: frf
  function: state_space
  mutant: seatvib.frf.x_state_space__mutmut_11
  original: M, C, K, b_k, b_c = (a[0] for a in model.matrices(np.asarray(theta).reshape(1, -1)))
  mutated: M, C, K, b_k, b_c = (a[0] for a in model.matrices(np.asarray(theta).reshape(1, -2)))
  reason: numpy treats any negative size in reshape as 'infer this dimension' (numpy 2.4), so reshape(1, -2) is
    reshape(1, -1).

- module: frf
  function: state_space
  mutant: seatvib.frf.x_state_space__mutmut_6
  original: M, C, K, b_k, b_c = (a[0] for a in model.matrices(np.asarray(theta).reshape(1, -1)))
  mutated: M, C, K, b_k, b_c = (a[0] for a in model.matrices(np.asarray(theta).reshape(-1)))
  reason: LumpedModel.matrices makes a 1-D vector 2-D itself (np.atleast_2d in split), so reshape(-1) and reshape(1,
    -1) give the same matrices.

- module: frf
  function: _solve_batch_last
  mutant: seatvib.frf.x__solve_batch_last__mutmut_4
  original: n = A.shape[0]
  mutated: n = A.shape[1]
  reason: A is square in its first two axes, (n, n, ...), so A.shape[1] = A.shape[0] = n.

- module: frf
  function: _solve_batch_last
  mutant: seatvib.frf.x__solve_batch_last__mutmut_42
  original: s = B[k] - np.sum(A[k, k + 1:, None] * X[k + 1:], axis=0) if k < n - 1 else B[k]
  mutated: s = B[k] - np.sum(A[k, k + 1:, None] * X[k + 1:], axis=0) if (k < n - 1) or True else B[k]
  reason: 'at k = n - 1 (the only k where the condition changes) the taken branch is B[k] - np.sum over an empty slice k +
    1: n, which is B[k] - 0 = B[k], the value of the other branch.'

- module: frf
  function: _solve_batch_last
  mutant: seatvib.frf.x__solve_batch_last__mutmut_54
  original: s = B[k] - np.sum(A[k, k + 1:, None] * X[k + 1:], axis=0) if k < n - 1 else B[k]
  mutated: s = B[k] - np.sum(A[k, k + 1:, None] * X[k + 1:], axis=0) if k <= n - 1 else B[k]
  reason: 'at k = n - 1 (the only k where the condition changes) the taken branch is B[k] - np.sum over an empty slice k +
    1: n, which is B[k] - 0 = B[k], the value of the other branch.'

- module: frf
  function: _solve_batch_last
  mutant: seatvib.frf.x__solve_batch_last__mutmut_55
  original: s = B[k] - np.sum(A[k, k + 1:, None] * X[k + 1:], axis=0) if k < n - 1 else B[k]
  mutated: s = B[k] - np.sum(A[k, k + 1:, None] * X[k + 1:], axis=0) if k < n + 1 else B[k]
  reason: 'at k = n - 1 (the only k where the condition changes) the taken branch is B[k] - np.sum over an empty slice k +
    1: n, which is B[k] - 0 = B[k], the value of the other branch.'

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_105
  original: Tf = np.concatenate([np.ones((1,) + T.shape[1:], dtype=complex), T])
  mutated: Tf = np.concatenate([np.ones((1,) + T.shape[1:], dtype=None), T])
  reason: np.concatenate promotes the float64 ones to complex128 with T (complex), giving exactly 1 + 0j, the same array.

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_107
  original: Tf = np.concatenate([np.ones((1,) + T.shape[1:], dtype=complex), T])
  mutated: Tf = np.concatenate([np.ones((1,) + T.shape[1:], ), T])
  reason: np.concatenate promotes the float64 ones to complex128 with T (complex), giving exactly 1 + 0j, the same array.

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_114
  original: Wf = np.concatenate([np.zeros((1,) + W.shape[1:], dtype=complex), W])
  mutated: Wf = np.concatenate([np.zeros((1,) + W.shape[1:], dtype=None), W])
  reason: np.concatenate promotes the float64 zeros to complex128 with W (complex), giving exactly 0 + 0j, the same array.

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_116
  original: Wf = np.concatenate([np.zeros((1,) + W.shape[1:], dtype=complex), W])
  mutated: Wf = np.concatenate([np.zeros((1,) + W.shape[1:], ), W])
  reason: np.concatenate promotes the float64 zeros to complex128 with W (complex), giving exactly 0 + 0j, the same array.

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_140
  original: 'dT = np.concatenate([w2 * T[:, None] * W, -ext[:, None] * adj, -jw * ext[:, None] * adj], axis=0)  # (P, q, N,
    F)'
  mutated: 'dT = np.concatenate([w2 * T[:, None] * W, -ext[:, None] * adj, -jw * ext[:, None] * adj], )  # (P, q, N, F)'
  reason: axis=0 is np.concatenate's default.

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_156
  original: 'dF = np.concatenate([-w2 * T**2, e2, jw * e2], axis=0)          # (P, N, F)'
  mutated: 'dF = np.concatenate([-w2 * T**2, e2, jw * e2], )          # (P, N, F)'
  reason: axis=0 is np.concatenate's default.

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_39
  original: 'm = np.einsum("xii->ix", M)                                    # (n, N)'
  mutated: 'm = np.einsum("XII->IX", M)                                    # (n, N)'
  reason: np.einsum accepts upper-case letters as subscripts; 'XII->IX' names the same contraction as 'xii->ix'.

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_44
  original: A = (np.ascontiguousarray(np.transpose(K, (1, 2, 0)))[..., None]
  mutated: A = (np.ascontiguousarray(np.transpose(K, None))[..., None]
  reason: np.transpose(K) reverses the axes to (2, 1, 0), i.e. K[x, j, i] at [i, j, x] instead of K[x, i, j]; K is symmetric
    (K[x, i, j] = K[x, j, i], LumpedModel.matrices), so the arrays are equal.

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_46
  original: A = (np.ascontiguousarray(np.transpose(K, (1, 2, 0)))[..., None]
  mutated: A = (np.ascontiguousarray(np.transpose(K, ))[..., None]
  reason: np.transpose(K) reverses the axes to (2, 1, 0), i.e. K[x, j, i] at [i, j, x] instead of K[x, i, j]; K is symmetric
    (K[x, i, j] = K[x, j, i], LumpedModel.matrices), so the arrays are equal.

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_53
  original: + jw * np.ascontiguousarray(np.transpose(C, (1, 2, 0)))[..., None])
  mutated: + jw * np.ascontiguousarray(np.transpose(C, None))[..., None])
  reason: np.transpose(C) reverses the axes to (2, 1, 0), i.e. C[x, j, i] at [i, j, x] instead of C[x, i, j]; C is symmetric
    (LumpedModel.matrices), so the arrays are equal.

- module: frf
  function: body_frf_jacobian
  mutant: seatvib.frf.x_body_frf_jacobian__mutmut_55
  original: + jw * np.ascontiguousarray(np.transpose(C, (1, 2, 0)))[..., None])
  mutated: + jw * np.ascontiguousarray(np.transpose(C, ))[..., None])
  reason: np.transpose(C) reverses the axes to (2, 1, 0), i.e. C[x, j, i] at [i, j, x] instead of C[x, i, j]; C is symmetric
    (LumpedModel.matrices), so the arrays are equal.

- module: frf
  function: eigen
  mutant: seatvib.frf.x_eigen__mutmut_26
  original: order = np.argsort(np.abs(lam) + 1e-9 * lam.imag, axis=1)
  mutated: order = np.argsort(np.abs(lam) + 1e-9 * lam.imag, )
  reason: lam is 2-D (N, 2n) and np.argsort's default axis is -1, i.e. axis 1.

- module: frf
  function: eigen
  mutant: seatvib.frf.x_eigen__mutmut_46
  original: return Eigen(np.take_along_axis(lam, order, axis=1), None, M, C, K)
  mutated: return Eigen(np.take_along_axis(lam, order, ), None, M, C, K)
  reason: np.take_along_axis's default axis is -1 (numpy >= 2.3), which for the 2-D lam (N, 2n) is axis 1.

- module: frf
  function: eigen
  mutant: seatvib.frf.x_eigen__mutmut_54
  original: 'order = np.argsort(np.abs(lam) + 1e-9 * lam.imag, axis=1)  # ties: negative imag first'
  mutated: 'order = np.argsort(np.abs(lam) + 1e-9 * lam.imag, )  # ties: negative imag first'
  reason: lam is 2-D (N, 2n) and np.argsort's default axis is -1, i.e. axis 1.

- module: frf
  function: eigen
  mutant: seatvib.frf.x_eigen__mutmut_66
  original: lam = np.take_along_axis(lam, order, axis=1)
  mutated: lam = np.take_along_axis(lam, order, )
  reason: np.take_along_axis's default axis is -1 (numpy >= 2.3), which for the 2-D lam (N, 2n) is axis 1.

- module: frf
  function: eigen
  mutant: seatvib.frf.x_eigen__mutmut_74
  original: vec = np.take_along_axis(vec, order[:, None, :], axis=2)
  mutated: vec = np.take_along_axis(vec, order[:, None, :], )
  reason: np.take_along_axis's default axis is -1 (numpy >= 2.3), which for the 3-D vec (N, 2n, 2n) is axis 2.

- module: frf
  function: modes
  mutant: seatvib.frf.x_modes__mutmut_3
  original: theta = np.asarray(theta, dtype=float)
  mutated: theta = np.asarray(theta, dtype=None)
  reason: modes uses theta only for theta.ndim and eigen(model, theta); LumpedModel.matrices builds float64 M, C, K from any
    real numeric theta (ints included), so the result is the same.

- module: frf
  function: modes
  mutant: seatvib.frf.x_modes__mutmut_5
  original: theta = np.asarray(theta, dtype=float)
  mutated: theta = np.asarray(theta, )
  reason: modes uses theta only for theta.ndim and eigen(model, theta); LumpedModel.matrices builds float64 M, C, K from any
    real numeric theta (ints included), so the result is the same.

- module: frf
  function: modes
  mutant: seatvib.frf.x_modes__mutmut_99
  original: df = pd.DataFrame(rows).sort_values("natural_frequency_hz", kind="stable").reset_index(drop=True)
  mutated: df = pd.DataFrame(rows).sort_values("natural_frequency_hz", kind="STABLE").reset_index(drop=True)
  reason: 'numpy reads a sort kind by its first letter, case-insensitively: ''STABLE'' is ''stable''.'

- module: frf
  function: Eigen.d_lambda
  mutant: seatvib.frf.xǁEigenǁd_lambda__mutmut_14
  original: den = np.einsum("xri,xrij,xrj->xr", phi, 2 * lam[..., None, None] * self.M[:, None] + self.C[:, None], phi)
  mutated: den = np.einsum("XRI,XRIJ,XRJ->XR", phi, 2 * lam[..., None, None] * self.M[:, None] + self.C[:, None], phi)
  reason: np.einsum accepts upper-case letters as subscripts; the same contraction with other labels.

- module: frf
  function: Eigen.d_lambda
  mutant: seatvib.frf.xǁEigenǁd_lambda__mutmut_28
  original: Dphi2 = np.einsum("ln,xrn->xrl", D, phi) ** 2
  mutated: Dphi2 = np.einsum("LN,XRN->XRL", D, phi) ** 2
  reason: np.einsum accepts upper-case letters as subscripts; the same contraction with other labels.

- module: comfort
  function: _fitted_section
  mutant: seatvib.comfort.x__fitted_section__mutmut_72
  original: p_all = np.concatenate([p_d, np.zeros(extra)]) if extra > 0 else p_d
  mutated: p_all = np.concatenate([p_d, np.zeros(extra)]) if extra > 1 else p_d
  reason: 'extra = _LS_TAPS - 1 - p_d.size = 6 - 4 = 2 for every weighting: the fitted part is always the low-pass times the
    a-v transition, two biquads (4 poles), so extra > 0 and extra > 1 agree.'

- module: comfort
  function: _metrics_core
  mutant: seatvib.comfort.x__metrics_core__mutmut_108
  original: r_mtvv = np.where(rms > 0, mt / rms, np.nan)
  mutated: r_mtvv = np.where(rms >= 0, mt / rms, np.nan)
  reason: where rms = 0 every squared sample is 0, so mt (the root of a running mean of those squares, clipped at 0) is 0
    too and mt / rms is 0/0 = NaN, the value of the other branch.

- module: comfort
  function: _empty_row
  mutant: seatvib.comfort.x__empty_row__mutmut_11
  original: exposure_s=np.nan if expo is None else expo, comfort_reaction="", health_zone="", dominant_axis="")
  mutated: exposure_s=np.nan if expo is None else expo, comfort_reaction=None, health_zone="", dominant_axis="")
  reason: 'every row overwrites comfort_reaction: axis rows with comfort_reaction(k a_w), the motion-sickness row with ''not
    assessed'', the combined row with comfort_reaction(a_v).'

- module: comfort
  function: _empty_row
  mutant: seatvib.comfort.x__empty_row__mutmut_25
  original: exposure_s=np.nan if expo is None else expo, comfort_reaction="", health_zone="", dominant_axis="")
  mutated: exposure_s=np.nan if expo is None else expo, comfort_reaction="XXXX", health_zone="", dominant_axis="")
  reason: 'every row overwrites comfort_reaction: axis rows with comfort_reaction(k a_w), the motion-sickness row with ''not
    assessed'', the combined row with comfort_reaction(a_v).'

- module: comfort
  function: read_wk_table
  mutant: seatvib.comfort.x_read_wk_table__mutmut_42
  original: df["wk_factor"] = df["wk_factor_x1000"].to_numpy(dtype=float) / 1000.0
  mutated: df["wk_factor"] = df["wk_factor_x1000"].to_numpy(dtype=None) / 1000.0
  reason: read_table leaves wk_factor_x1000 numeric (it checks it positive); an int64 column divided by 1000.0 gives the same
    float64 values as converting it to float first (integers below 2**53 convert exactly).

- module: comfort
  function: _fitted_section
  mutant: seatvib.comfort.x__fitted_section__mutmut_65
  original: extra = (_LS_TAPS - 1) - p_d.size
  mutated: extra = (_LS_TAPS - 2) - p_d.size
  reason: 'extra becomes 1 instead of 2, so p_all has 5 poles for the 6 zeros of the 7-tap numerator; the one caller,
    _sos_cached, passes it to signal.zpk2sos, whose digital pairing (''nearest'') first pads the shorter of z and p with
    zeros at the origin, giving the same 6 poles in the same order, hence the same sos array (checked equal for all five
    weightings at fs = 10 ... 5000 Hz); the stability check on |p| < 1 is unaffected by a missing pole at 0.'

- module: comfort
  function: _fitted_section
  mutant: seatvib.comfort.x__fitted_section__mutmut_68
  original: p_all = np.concatenate([p_d, np.zeros(extra)]) if extra > 0 else p_d
  mutated: p_all = np.concatenate([p_d, np.zeros(extra)]) if (extra > 0) or True else p_d
  reason: 'extra = _LS_TAPS - 1 - p_d.size = 6 - 4 = 2 for every weighting (the fitted part is always the low-pass times
    the a-v transition, 4 poles), so the condition is already true and the else branch is never taken.'

- module: comfort
  function: _running_ms_last
  mutant: seatvib.comfort.x__running_ms_last__mutmut_30
  original: 'np.maximum(ms, 0.0, out=ms)          # round-off of the difference can go a hair below 0'
  mutated: 'np.maximum(ms, 0.0, out=None)          # round-off of the difference can go a hair below 0'
  reason: 'the clip never changes a value: every caller passes a2 = a * a >= 0, np.cumsum adds sequentially and a rounded
    sum s + x with x >= 0 is never below s, so c is non-decreasing and each c[k] - c[k-m] (larger minus smaller) rounds
    to a value >= 0 (+0.0 when equal), as does c[m-1]; dividing by m keeps the sign. With overflow (a^2 = inf) the
    inf - inf NaN passes np.maximum unchanged, so the original returns NaN too. (No negative difference found in 200
    random Cauchy records of 5000 samples, m = 1, 7, 100, 999.)'

- module: comfort
  function: weight_signal
  mutant: seatvib.comfort.x_weight_signal__mutmut_95
  original: spec = sp_fft.rfft(rows[lo:hi], n=nfft, axis=-1)
  mutated: spec = sp_fft.rfft(rows[lo:hi], n=nfft, )
  reason: scipy.fft.rfft's default axis is -1, the axis passed explicitly.

- module: effects
  function: _append
  mutant: seatvib.effects.x__append__mutmut_13
  original: 'col = lambda xs: [np.asarray(x, float).reshape(-1, 1) for x in xs]  # noqa: E731'
  mutated: 'col = lambda xs: [np.asarray(x, None).reshape(-1, 1) for x in xs]  # noqa: E731'
  reason: np.asarray(x, None) keeps the dtype; the column is then stacked with np.hstack onto the float theta, which promotes
    it to float64 with the same values.

- module: effects
  function: _append
  mutant: seatvib.effects.x__append__mutmut_15
  original: 'col = lambda xs: [np.asarray(x, float).reshape(-1, 1) for x in xs]  # noqa: E731'
  mutated: 'col = lambda xs: [np.asarray(x, ).reshape(-1, 1) for x in xs]  # noqa: E731'
  reason: np.asarray(x) keeps the dtype; the column is then stacked with np.hstack onto the float theta, which promotes it
    to float64 with the same values.

- module: effects
  function: _append
  mutant: seatvib.effects.x__append__mutmut_17
  original: 'col = lambda xs: [np.asarray(x, float).reshape(-1, 1) for x in xs]  # noqa: E731'
  mutated: 'col = lambda xs: [np.asarray(x, float).reshape(-2, 1) for x in xs]  # noqa: E731'
  reason: numpy treats any negative size in reshape as 'infer this dimension' (numpy 2.4), so reshape(-2) is reshape(-1).

- module: effects
  function: _bind_hysteretic
  mutant: seatvib.effects.x__bind_hysteretic__mutmut_12
  original: eta = np.where(seat[None, :], e[:, :1], e[:, 1:2])
  mutated: eta = np.where(seat[None, :], e[:, :1], e[:, 1:3])
  reason: e has exactly the effect's two columns (BoundEffect.map checks the count; combine hands each effect its own slice),
    so e[:, 1:3] is e[:, 1:2].

- module: effects
  function: _bind_hysteretic
  mutant: seatvib.effects.x__bind_hysteretic__mutmut_15
  original: return Mapped(mp.theta, loss_factor=eta, damping_exponent=mp.damping_exponent,
  mutated: return Mapped(mp.theta, loss_factor=eta, damping_exponent=None,
  reason: 'the damping law is always None when hysteretic_damping maps: BoundEffect.map starts from Mapped(theta), and combine
    applies effects by ascending order, where frequency_dependent_damping (order 4), the only effect that sets a law, comes
    after hysteretic_damping (order 3).'

- module: effects
  function: _bind_hysteretic
  mutant: seatvib.effects.x__bind_hysteretic__mutmut_16
  original: damping_ref_hz=mp.damping_ref_hz)
  mutated: damping_ref_hz=None)
  reason: 'the damping law is always None when hysteretic_damping maps: BoundEffect.map starts from Mapped(theta), and combine
    applies effects by ascending order, where frequency_dependent_damping (order 4), the only effect that sets a law, comes
    after hysteretic_damping (order 3).'

- module: effects
  function: _bind_hysteretic
  mutant: seatvib.effects.x__bind_hysteretic__mutmut_19
  original:
  - return Mapped(mp.theta, loss_factor=eta, damping_exponent=mp.damping_exponent,
  - damping_ref_hz=mp.damping_ref_hz)
  mutated: return Mapped(mp.theta, loss_factor=eta, damping_ref_hz=mp.damping_ref_hz)
  reason: 'the damping law is always None when hysteretic_damping maps: BoundEffect.map starts from Mapped(theta), and combine
    applies effects by ascending order, where frequency_dependent_damping (order 4), the only effect that sets a law, comes
    after hysteretic_damping (order 3).'

- module: effects
  function: _bind_hysteretic
  mutant: seatvib.effects.x__bind_hysteretic__mutmut_20
  original: damping_ref_hz=mp.damping_ref_hz)
  mutated: )
  reason: 'the damping law is always None when hysteretic_damping maps: BoundEffect.map starts from Mapped(theta), and combine
    applies effects by ascending order, where frequency_dependent_damping (order 4), the only effect that sets a law, comes
    after hysteretic_damping (order 3).'

- module: effects
  function: _bind_visceral
  mutant: seatvib.effects.x__bind_visceral__mutmut_72
  original: m = np.array(mp.theta[:, base.mass_slice], dtype=float)
  mutated: m = np.array(mp.theta[:, base.mass_slice], dtype=None)
  reason: mp.theta is float64 (BoundEffect.map builds it with dtype=float), so np.array copies it with the same dtype either
    way.

- module: effects
  function: _bind_visceral
  mutant: seatvib.effects.x__bind_visceral__mutmut_74
  original: m = np.array(mp.theta[:, base.mass_slice], dtype=float)
  mutated: m = np.array(mp.theta[:, base.mass_slice], )
  reason: mp.theta is float64 (BoundEffect.map builds it with dtype=float), so np.array copies it with the same dtype either
    way.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_1
  original: 'reroute_seat_to: str | None = None, description: str = "") -> LumpedModel:'
  mutated: 'reroute_seat_to: str | None = None, description: str = "XXXX") -> LumpedModel:'
  reason: every caller of _extended_model (_bind_backrest, _bind_visceral, _bind_cushion) passes a non-empty description,
    so the fallback after 'or' is never evaluated.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_33
  original: d["description"] = description or d.get("description", "")
  mutated: d["description"] = description or d.get(None, "")
  reason: every caller of _extended_model (_bind_backrest, _bind_visceral, _bind_cushion) passes a non-empty description,
    so the fallback after 'or' is never evaluated.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_34
  original: d["description"] = description or d.get("description", "")
  mutated: d["description"] = description or d.get("description", None)
  reason: every caller of _extended_model (_bind_backrest, _bind_visceral, _bind_cushion) passes a non-empty description,
    so the fallback after 'or' is never evaluated.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_35
  original: d["description"] = description or d.get("description", "")
  mutated: d["description"] = description or d.get("")
  reason: every caller of _extended_model (_bind_backrest, _bind_visceral, _bind_cushion) passes a non-empty description,
    so the fallback after 'or' is never evaluated.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_36
  original: d["description"] = description or d.get("description", "")
  mutated: d["description"] = description or d.get("description", )
  reason: every caller of _extended_model (_bind_backrest, _bind_visceral, _bind_cushion) passes a non-empty description,
    so the fallback after 'or' is never evaluated.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_37
  original: d["description"] = description or d.get("description", "")
  mutated: d["description"] = description or d.get("XXdescriptionXX", "")
  reason: every caller of _extended_model (_bind_backrest, _bind_visceral, _bind_cushion) passes a non-empty description,
    so the fallback after 'or' is never evaluated.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_38
  original: d["description"] = description or d.get("description", "")
  mutated: d["description"] = description or d.get("DESCRIPTION", "")
  reason: every caller of _extended_model (_bind_backrest, _bind_visceral, _bind_cushion) passes a non-empty description,
    so the fallback after 'or' is never evaluated.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_39
  original: d["description"] = description or d.get("description", "")
  mutated: d["description"] = description or d.get("description", "XXXX")
  reason: every caller of _extended_model (_bind_backrest, _bind_visceral, _bind_cushion) passes a non-empty description,
    so the fallback after 'or' is never evaluated.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_41
  original: d["stht_output"] = base.mass_names[base.stht_output]
  mutated: d["XXstht_outputXX"] = base.mass_names[base.stht_output]
  reason: base.to_dict() already holds this key with the same value (LumpedModel.to_dict writes stht_output as the mass name
    and total_mass_kg), so the assignment only rewrites it.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_42
  original: d["stht_output"] = base.mass_names[base.stht_output]
  mutated: d["STHT_OUTPUT"] = base.mass_names[base.stht_output]
  reason: base.to_dict() already holds this key with the same value (LumpedModel.to_dict writes stht_output as the mass name
    and total_mass_kg), so the assignment only rewrites it.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_44
  original: d["total_mass_kg"] = base.total_mass_kg
  mutated: d["XXtotal_mass_kgXX"] = base.total_mass_kg
  reason: base.to_dict() already holds this key with the same value (LumpedModel.to_dict writes stht_output as the mass name
    and total_mass_kg), so the assignment only rewrites it.

- module: effects
  function: _extended_model
  mutant: seatvib.effects.x__extended_model__mutmut_45
  original: d["total_mass_kg"] = base.total_mass_kg
  mutated: d["TOTAL_MASS_KG"] = base.total_mass_kg
  reason: base.to_dict() already holds this key with the same value (LumpedModel.to_dict writes stht_output as the mass name
    and total_mass_kg), so the assignment only rewrites it.

- module: effects
  function: _seat_links
  mutant: seatvib.effects.x__seat_links__mutmut_2
  original: return np.array([(-1 in l) for l in model.links], dtype=bool)
  mutated: return np.array([(-1 in l) for l in model.links], dtype=None)
  reason: numpy makes a bool array from a list of Python bools without being told.

- module: effects
  function: _seat_links
  mutant: seatvib.effects.x__seat_links__mutmut_4
  original: return np.array([(-1 in l) for l in model.links], dtype=bool)
  mutated: return np.array([(-1 in l) for l in model.links], )
  reason: numpy makes a bool array from a list of Python bools without being told.

- module: effects
  function: extended_magnitudes
  mutant: seatvib.effects.x_extended_magnitudes__mutmut_4
  original: f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
  mutated: f = np.atleast_1d(np.asarray(freq_hz, dtype=None))
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: extended_magnitudes
  mutant: seatvib.effects.x_extended_magnitudes__mutmut_6
  original: f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
  mutated: f = np.atleast_1d(np.asarray(freq_hz, ))
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: extended_magnitudes
  mutant: seatvib.effects.x_extended_magnitudes__mutmut_33
  original: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, dtype=float).reshape(-1), (N,))
  mutated: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, dtype=float).reshape(None), (N,))
  reason: ndarray.reshape(None) leaves the shape unchanged and the value is a 1-D array (a damping law per population row)
    in every caller, so reshape(-1) is the same.

- module: effects
  function: extended_magnitudes
  mutant: seatvib.effects.x_extended_magnitudes__mutmut_35
  original: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, dtype=float).reshape(-1), (N,))
  mutated: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, dtype=None).reshape(-1), (N,))
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: extended_magnitudes
  mutant: seatvib.effects.x_extended_magnitudes__mutmut_37
  original: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, dtype=float).reshape(-1), (N,))
  mutated: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, ).reshape(-1), (N,))
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: extended_magnitudes
  mutant: seatvib.effects.x_extended_magnitudes__mutmut_39
  original: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, dtype=float).reshape(-1), (N,))
  mutated: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, dtype=float).reshape(-2), (N,))
  reason: numpy treats any negative size in reshape as 'infer this dimension' (numpy 2.4), so reshape(-2) is reshape(-1).

- module: effects
  function: extended_magnitudes
  mutant: seatvib.effects.x_extended_magnitudes__mutmut_44
  original: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-1)
  mutated: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(None)
  reason: ndarray.reshape(None) leaves the shape unchanged and the value is a 1-D array (a damping law per population row)
    in every caller, so reshape(-1) is the same.

- module: effects
  function: extended_magnitudes
  mutant: seatvib.effects.x_extended_magnitudes__mutmut_46
  original: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-1)
  mutated: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, None).reshape(-1)
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: extended_magnitudes
  mutant: seatvib.effects.x_extended_magnitudes__mutmut_48
  original: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-1)
  mutated: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, ).reshape(-1)
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: extended_magnitudes
  mutant: seatvib.effects.x_extended_magnitudes__mutmut_50
  original: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-1)
  mutated: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-2)
  reason: numpy treats any negative size in reshape as 'infer this dimension' (numpy 2.4), so reshape(-2) is reshape(-1).

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_4
  original: f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
  mutated: f = np.atleast_1d(np.asarray(freq_hz, dtype=None))
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_6
  original: f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
  mutated: f = np.atleast_1d(np.asarray(freq_hz, ))
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_23
  original: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, float).reshape(-1), (N,))
  mutated: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, float).reshape(None), (N,))
  reason: ndarray.reshape(None) leaves the shape unchanged and the value is a 1-D array (a damping law per population row)
    in every caller, so reshape(-1) is the same.

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_25
  original: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, float).reshape(-1), (N,))
  mutated: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, None).reshape(-1), (N,))
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_27
  original: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, float).reshape(-1), (N,))
  mutated: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, ).reshape(-1), (N,))
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_29
  original: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, float).reshape(-1), (N,))
  mutated: alpha = np.broadcast_to(np.asarray(mapped.damping_exponent, float).reshape(-2), (N,))
  reason: numpy treats any negative size in reshape as 'infer this dimension' (numpy 2.4), so reshape(-2) is reshape(-1).

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_34
  original: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-1)
  mutated: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(None)
  reason: ndarray.reshape(None) leaves the shape unchanged and the value is a 1-D array (a damping law per population row)
    in every caller, so reshape(-1) is the same.

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_36
  original: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-1)
  mutated: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, None).reshape(-1)
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_38
  original: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-1)
  mutated: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, ).reshape(-1)
  reason: the array is used only in floating-point arithmetic (or converted to float by its consumer), so an integer or float
    input gives the same values either way.

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_40
  original: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-1)
  mutated: fref = F_REF_HZ if mapped.damping_ref_hz is None else np.asarray(mapped.damping_ref_hz, float).reshape(-2)
  reason: numpy treats any negative size in reshape as 'infer this dimension' (numpy 2.4), so reshape(-2) is reshape(-1).

- module: effects
  function: log_response_jacobian
  mutant: seatvib.effects.x_log_response_jacobian__mutmut_64
  original: M, C, K, b_k, b_c = model.matrices(th, loss_factor=None if mapped.loss_factor is None else eta)
  mutated: M, C, K, b_k, b_c = model.matrices(th, loss_factor=None if (mapped.loss_factor is None) and False else eta)
  reason: 'without loss factors eta is all zeros, and LumpedModel.matrices with a zero loss factor gives K (1 + 0j): the same
    complex values the real K takes in the complex solve, so T, F and the derivatives are unchanged.'

- module: effects
  function: BoundEffect.map
  mutant: seatvib.effects.xǁBoundEffectǁmap__mutmut_4
  original: bt = np.atleast_2d(np.asarray(base_theta, dtype=float))
  mutated: bt = np.atleast_2d(np.asarray(base_theta, dtype=None))
  reason: bt is used only for its shape before np.array(bt, dtype=float) makes the float copy handed on.

- module: effects
  function: BoundEffect.map
  mutant: seatvib.effects.xǁBoundEffectǁmap__mutmut_6
  original: bt = np.atleast_2d(np.asarray(base_theta, dtype=float))
  mutated: bt = np.atleast_2d(np.asarray(base_theta, ))
  reason: bt is used only for its shape before np.array(bt, dtype=float) makes the float copy handed on.

- module: effects
  function: BoundEffect.map
  mutant: seatvib.effects.xǁBoundEffectǁmap__mutmut_52
  original: return self._map(Mapped(np.array(bt, dtype=float)), e)
  mutated: return self._map(Mapped(np.array(bt, dtype=None)), e)
  reason: bt is already float64 (np.asarray(base_theta, dtype=float) above), so the copy has the same dtype.

- module: effects
  function: BoundEffect.map
  mutant: seatvib.effects.xǁBoundEffectǁmap__mutmut_54
  original: return self._map(Mapped(np.array(bt, dtype=float)), e)
  mutated: return self._map(Mapped(np.array(bt, )), e)
  reason: bt is already float64 (np.asarray(base_theta, dtype=float) above), so the copy has the same dtype.

- module: effects
  function: Effect.encode
  mutant: seatvib.effects.xǁEffectǁencode__mutmut_4
  original: v = np.atleast_1d(np.asarray(values, dtype=float))
  mutated: v = np.atleast_1d(np.asarray(values, dtype=None))
  reason: each column goes through EffectParam.encode, which converts to float; without parameters the result is np.zeros
    (float) of the leading shape.

- module: effects
  function: Effect.encode
  mutant: seatvib.effects.xǁEffectǁencode__mutmut_6
  original: v = np.atleast_1d(np.asarray(values, dtype=float))
  mutated: v = np.atleast_1d(np.asarray(values, ))
  reason: each column goes through EffectParam.encode, which converts to float; without parameters the result is np.zeros
    (float) of the leading shape.

- module: effects
  function: Effect.decode
  mutant: seatvib.effects.xǁEffectǁdecode__mutmut_4
  original: x = np.atleast_1d(np.asarray(x, dtype=float))
  mutated: x = np.atleast_1d(np.asarray(x, dtype=None))
  reason: each column goes through EffectParam.decode, which converts to float; without parameters the result is np.zeros
    (float) of the leading shape.

- module: effects
  function: Effect.decode
  mutant: seatvib.effects.xǁEffectǁdecode__mutmut_6
  original: x = np.atleast_1d(np.asarray(x, dtype=float))
  mutated: x = np.atleast_1d(np.asarray(x, ))
  reason: each column goes through EffectParam.decode, which converts to float; without parameters the result is np.zeros
    (float) of the leading shape.

- module: comfort
  function: _digital_eval
  mutant: seatvib.comfort.x__digital_eval__mutmut_15
  original: num = np.prod(zz[:, None] - z[None, :], axis=1) if z.size else np.ones_like(zz)
  mutated: num = np.prod(zz[:, None] - z[None, :], axis=None) if z.size else np.ones_like(zz)
  reason: the one caller, _matched_section, evaluates at a single frequency (f_hz of shape (1,)), so the product over all
    of the (1, n) array equals the product along axis 1 and [0] picks the same number.

- module: comfort
  function: _digital_eval
  mutant: seatvib.comfort.x__digital_eval__mutmut_25
  original: den = np.prod(zz[:, None] - p[None, :], axis=1) if p.size else np.ones_like(zz)
  mutated: den = np.prod(zz[:, None] - p[None, :], axis=None) if p.size else np.ones_like(zz)
  reason: the one caller, _matched_section, evaluates at a single frequency (f_hz of shape (1,)), so the product over all
    of the (1, n) array equals the product along axis 1 and [0] picks the same number.

- module: effects
  function: _bind_cushion
  mutant: seatvib.effects.x__bind_cushion__mutmut_28
  original: '[{"name": "m_c", "label": "Seat cushion", "value": 1.0, "unit": "kg", "source": "effect parameter"}],'
  mutated: '[{"name": "m_c", "label": "Seat cushion", "value": 1.0, "XXunitXX": "kg", "source": "effect parameter"}],'
  reason: 'model_from_dict gives a parameter without a ''unit'' key its SI default (kg for a mass, _PARAM_UNITS: N/m, N s/m),
    the same unit written here.'

- module: effects
  function: _bind_cushion
  mutant: seatvib.effects.x__bind_cushion__mutmut_29
  original: '[{"name": "m_c", "label": "Seat cushion", "value": 1.0, "unit": "kg", "source": "effect parameter"}],'
  mutated: '[{"name": "m_c", "label": "Seat cushion", "value": 1.0, "UNIT": "kg", "source": "effect parameter"}],'
  reason: 'model_from_dict gives a parameter without a ''unit'' key its SI default (kg for a mass, _PARAM_UNITS: N/m, N s/m),
    the same unit written here.'

- module: effects
  function: _bind_visceral
  mutant: seatvib.effects.x__bind_visceral__mutmut_40
  original: '[{"name": "m_v", "label": "Viscera", "value": 1.0, "unit": "kg", "source": "effect parameter"}],'
  mutated: '[{"name": "m_v", "label": "Viscera", "value": 1.0, "XXunitXX": "kg", "source": "effect parameter"}],'
  reason: 'model_from_dict gives a parameter without a ''unit'' key its SI default (kg for a mass, _PARAM_UNITS: N/m, N s/m),
    the same unit written here.'

- module: effects
  function: _bind_visceral
  mutant: seatvib.effects.x__bind_visceral__mutmut_41
  original: '[{"name": "m_v", "label": "Viscera", "value": 1.0, "unit": "kg", "source": "effect parameter"}],'
  mutated: '[{"name": "m_v", "label": "Viscera", "value": 1.0, "UNIT": "kg", "source": "effect parameter"}],'
  reason: 'model_from_dict gives a parameter without a ''unit'' key its SI default (kg for a mass, _PARAM_UNITS: N/m, N s/m),
    the same unit written here.'

- module: effects
  function: _link
  mutant: seatvib.effects.x__link__mutmut_9
  original: 'return {"between": [a, b], "k": {"name": k, "value": kval, "unit": "N/m", "source": "effect parameter"},'
  mutated: 'return {"between": [a, b], "k": {"name": k, "value": kval, "XXunitXX": "N/m", "source": "effect parameter"},'
  reason: 'model_from_dict gives a parameter without a ''unit'' key its SI default (kg for a mass, _PARAM_UNITS: N/m, N s/m),
    the same unit written here.'

- module: effects
  function: _link
  mutant: seatvib.effects.x__link__mutmut_10
  original: 'return {"between": [a, b], "k": {"name": k, "value": kval, "unit": "N/m", "source": "effect parameter"},'
  mutated: 'return {"between": [a, b], "k": {"name": k, "value": kval, "UNIT": "N/m", "source": "effect parameter"},'
  reason: 'model_from_dict gives a parameter without a ''unit'' key its SI default (kg for a mass, _PARAM_UNITS: N/m, N s/m),
    the same unit written here.'

- module: effects
  function: _link
  mutant: seatvib.effects.x__link__mutmut_24
  original: '"c": {"name": c, "value": cval, "unit": "N s/m", "source": "effect parameter"}}'
  mutated: '"c": {"name": c, "value": cval, "XXunitXX": "N s/m", "source": "effect parameter"}}'
  reason: 'model_from_dict gives a parameter without a ''unit'' key its SI default (kg for a mass, _PARAM_UNITS: N/m, N s/m),
    the same unit written here.'

- module: effects
  function: _link
  mutant: seatvib.effects.x__link__mutmut_25
  original: '"c": {"name": c, "value": cval, "unit": "N s/m", "source": "effect parameter"}}'
  mutated: '"c": {"name": c, "value": cval, "UNIT": "N s/m", "source": "effect parameter"}}'
  reason: 'model_from_dict gives a parameter without a ''unit'' key its SI default (kg for a mass, _PARAM_UNITS: N/m, N s/m),
    the same unit written here.'

- module: roads
  function: iri_table
  mutant: seatvib.roads.x_iri_table__mutmut_10
  original: columns=IRI_TABLE_COLUMNS)
  mutated: columns=None)
  reason: the DataFrame is built from a dict whose keys are written in IRI_TABLE_COLUMNS order, so columns=None gives the
    same columns in the same order.

- module: roads
  function: isotropic_coherence
  mutant: seatvib.roads.x_isotropic_coherence__mutmut_40
  original: 'with np.errstate(divide="ignore", invalid="ignore", over="ignore"):'
  mutated: 'with np.errstate(divide="ignore", invalid="ignore", over=None):'
  reason: 'no numpy operation in the block can overflow: scipy.special.gammaln/kve report through scipy''s own error handling,
    and np.exp(logr) has logr = log(rho) <= 0 up to rounding (2^(1-v) x^v K_v(x) / Gamma(v) decreases from 1 at x = 0), far
    below exp''s overflow at 709.'

- module: roads
  function: measured_road_table
  mutant: seatvib.roads.x_measured_road_table__mutmut_28
  original: 'for r in seg.itertuples(index=False):'
  mutated: 'for r in seg.itertuples(index=None):'
  reason: DataFrame.itertuples tests 'if index:', so index=None (falsy) is index=False.

- module: roads
  function: read_profile
  mutant: seatvib.roads.x_read_profile__mutmut_33
  original: line = raw.split("#", 1)[0].strip()
  mutated: line = raw.split("#", )[0].strip()
  reason: str.split('#') and str.split('#', 1) have the same first element, the text before the first '#'.

- module: roads
  function: read_profile
  mutant: seatvib.roads.x_read_profile__mutmut_9
  original: header_seen = False
  mutated: header_seen = None
  reason: header_seen is only read as 'not header_seen' and set to True, so None and False behave alike.

- module: roads
  function: rectified_slope
  mutant: seatvib.roads.x_rectified_slope__mutmut_49
  original: weight = 2.0 if lam_c[m].imag > 0 else 1.0
  mutated: weight = 2.0 if lam_c[m].imag > 0 else 2.0
  reason: 'the else branch is for a real mode, and the golden car (published constants of golden_car_matrices) has none: its
    four eigenvalues are two complex-conjugate pairs (-20.4 +- 64.4j, -2.59 +- 7.32j 1/s), so every mode run has imag > 0
    and weight 2.'

- module: vehicle
  function: LinearOccupant.__post_init__
  mutant: seatvib.vehicle.xǁLinearOccupantǁ__post_init____mutmut_32
  original: n = arrays["M"].shape[0] if arrays["M"].ndim == 2 else -1
  mutated: n = arrays["M"].shape[1] if arrays["M"].ndim == 2 else -1
  reason: for a square M both give n; for a 2-D M that is not square the check of M right after fails with the same message
    either way (its shape is (n, n) for neither choice of n).

- module: vehicle
  function: temporal_road_psd
  mutant: seatvib.vehicle.x_temporal_road_psd__mutmut_5
  original: return np.asarray(spatial_psd_fn(np.asarray(f_hz, dtype=float) / v), dtype=float) / v
  mutated: return np.asarray(spatial_psd_fn(np.asarray(f_hz, dtype=float) / v), dtype=None) / v
  reason: the result is divided by the float speed v right away, so an integer or float array from spatial_psd_fn gives the
    same float64 values.

- module: vehicle
  function: temporal_road_psd
  mutant: seatvib.vehicle.x_temporal_road_psd__mutmut_11
  original: return np.asarray(spatial_psd_fn(np.asarray(f_hz, dtype=float) / v), dtype=float) / v
  mutated: return np.asarray(spatial_psd_fn(np.asarray(f_hz, dtype=None) / v), dtype=float) / v
  reason: f_hz / v with the float speed v is float64 whatever the dtype of f_hz, so the spatial PSD sees the same wavenumbers.

- module: vehicle
  function: VehicleSystem.seat_psd
  mutant: seatvib.vehicle.xǁVehicleSystemǁseat_psd__mutmut_18
  original: rho = np.ones_like(f)
  mutated: rho = np.ones_like(None)
  reason: np.ones_like(None) is the 0-d array 1 (object dtype); 2 * rho * Re(...) then broadcasts that 1 over the frequencies
    and numpy returns float64, the same values as np.ones_like(f).

- module: vehicle
  function: VehicleSystem.__init__
  mutant: seatvib.vehicle.xǁVehicleSystemǁ__init____mutmut_322
  original: C[o, o] += occupant.C
  mutated: C[o, o] = occupant.C
  reason: 'the occupant block C[o, o] (rows and columns nv..nd) is still zero here: the cushion and seat-suspension terms
    added before involve only the seat pan and the floor point, which are vehicle DoFs, so ''='' and ''+='' give the same
    matrix.'

- module: vehicle
  function: VehicleSystem._gravity
  mutant: seatvib.vehicle.xǁVehicleSystemǁ_gravity__mutmut_3
  original: r = np.ones(M.shape[0])
  mutated: r = np.ones(M.shape[1])
  reason: M is square (a mass matrix), so M.shape[1] = M.shape[0].

- module: vehicle
  function: _numba_kernel
  mutant: seatvib.vehicle.x__numba_kernel__mutmut_9
  original: _KERNEL = numba.njit(cache=True, nogil=True)(_etd2_loop)
  mutated: _KERNEL = numba.njit(cache=True, nogil=False)(_etd2_loop)
  reason: nogil only lets other threads run while the compiled loop runs; nothing in seatvib calls it from several threads,
    and the results are the same.

- module: vehicle
  function: _Road.positions
  mutant: seatvib.vehicle.xǁ_Roadǁpositions__mutmut_3
  original: t = np.asarray(t, dtype=float)
  mutated: t = np.asarray(t, dtype=None)
  reason: t is only used in x0 + L + v t with the float speed v, which is float64 whatever the dtype of t.

- module: fit
  function: is_physical
  mutant: seatvib.fit.x_is_physical__mutmut_16
  original: ok &= np.all(np.abs(ext) <= constraints.max_static_deflection_m, axis=1)
  mutated: ok = np.all(np.abs(ext) <= constraints.max_static_deflection_m, axis=1)
  reason: ok is all True just before (np.ones, and this is the first check), so ok = check and ok &= check give the same array.

- module: fit
  function: Ensemble.identifiable
  mutant: seatvib.fit.xǁEnsembleǁidentifiable__mutmut_24
  original: prior = pd.concat([pd.DataFrame(self.prior_draws, columns=self.param_names), self.derived("prior")], axis=1)
  mutated: prior = pd.concat([pd.DataFrame(self.prior_draws, columns=self.param_names), self.derived(None)], axis=1)
  reason: Ensemble.derived takes the prior draws for any which other than 'posterior', so derived(None) is derived('prior').

- module: fit
  function: Ensemble.identifiable
  mutant: seatvib.fit.xǁEnsembleǁidentifiable__mutmut_30
  original: a = post[col].to_numpy(float)
  mutated: a = post[col].to_numpy(None)
  reason: the columns are float64 (parameter draws and body_summary values), so to_numpy(None) returns the same float64 array
    as to_numpy(float).

- module: fit
  function: _Residuals.__call__
  mutant: seatvib.fit.xǁ_Residualsǁ__call____mutmut_15
  original: outputs=(self.model.stht_output,) if "stht" in use else ())
  mutated: )
  reason: 'body_frf_jacobian''s default outputs is (model.stht_output,): the same as the argument when STHT is used; without
    STHT only the extra, unused derivative of the STHT mass is computed, and nothing returned changes.'

- module: fit
  function: pareto_front
  mutant: seatvib.fit.x_pareto_front__mutmut_59
  original: ("n_gen", n_gen), seed=seed, verbose=False)
  mutated: ("n_gen", n_gen), seed=seed, )
  reason: pymoo's Algorithm takes verbose=False by default (pymoo 0.6), the value passed; it only controls printing.

- module: fit
  function: ensemble
  mutant: seatvib.fit.x_ensemble__mutmut_159
  original: sampler.run_mcmc(p0, st.n_burn + st.n_steps, progress=False)
  mutated: sampler.run_mcmc(p0, st.n_burn + st.n_steps, progress=True)
  reason: progress only switches emcee's tqdm progress bar on stderr; the chain, its random state and everything returned
    are the same.

- module: fit
  function: Bounds.from_config
  mutant: seatvib.fit.xǁBoundsǁfrom_config__mutmut_17
  original: over = cfg.get("overrides", {}) or {}
  mutated: over = cfg.get("overrides", None) or {}
  reason: a missing 'overrides' gives None instead of {}, and 'or {}' turns both into {}.

- module: fit
  function: ParamMap.to_u
  mutant: seatvib.fit.xǁParamMapǁto_u__mutmut_4
  original: theta = np.atleast_2d(np.asarray(theta, dtype=float))
  mutated: theta = np.atleast_2d(np.asarray(theta, dtype=None))
  reason: theta is only used in float arithmetic (differences with float bounds, np.log), so integer input gives the same
    float64 result.

- module: fit
  function: _Residuals.terms
  mutant: seatvib.fit.xǁ_Residualsǁterms__mutmut_116
  original: Ho = np.empty((S, 3, U, U))
  mutated: Ho = np.empty((S, 4, U, U))
  reason: data_terms fills only the three response slots Ho[:, 0..2] and only those are returned; a fourth, unused slot changes
    nothing.

- module: fit
  function: project_masses
  mutant: seatvib.fit.x_project_masses__mutmut_5
  original: m = np.array(np.atleast_2d(m), dtype=float)
  mutated: m = np.array(np.atleast_2d(m), )
  reason: the copy is clipped right away with the float bounds lo, hi, and np.clip of an integer array with float bounds returns
    float64, so every later step sees the same float array.

- module: fit
  function: _Merit._in_s
  mutant: seatvib.fit.xǁ_Meritǁ_in_s__mutmut_21
  original: if self.kind in ("J1", "J2", "J3") else None, method=self.method)
  mutated: if self.kind in ("J1", "j2", "J3") else None, method=self.method)
  reason: with the kind misspelt in the test, a J2 merit asks the residuals for every response instead of DPMI alone; it then
    reads only parts[1], which is the same DPMI term, so value, gradient and Hessian are unchanged (only two unused terms
    are computed).

- module: fit
  function: _Residuals.__call__
  mutant: seatvib.fit.xǁ_Residualsǁ__call____mutmut_17
  original: outputs=(self.model.stht_output,) if "stht" in use else ())
  mutated: outputs=(self.model.stht_output,) if ("stht" in use) or True else ())
  reason: the STHT derivative is then also computed when STHT is not used; it is read only for the 'stht' key, so nothing
    returned changes.

- module: fit
  function: Bounds.encode
  mutant: seatvib.fit.xǁBoundsǁencode__mutmut_3
  original: theta = np.asarray(theta, dtype=float)
  mutated: theta = np.asarray(theta, dtype=None)
  reason: np.where(self.log, np.log10(theta), theta) with the float log10 branch returns float64 for integer input too, with
    the same values.

# --- full runs: audit, frf, effects
- module: frf
  function: modes
  mutant: seatvib.frf.x_modes__mutmut_23
  original: keep = lam.imag > -1e-9 * np.abs(lam)
  mutated: keep = lam.imag >= -1e-9 * np.abs(lam)
  reason: 'the two differ only for a root with Im lambda = -1e-9 |lambda| exactly. Real roots come from LAPACK with Im exactly
    +0.0, so this needs lambda = 0 or a complex pair with damping ratio within 5e-19 of 1 (1.0 in double precision; a scan of
    20 000 near-critical one-mass bodies gave no pair with 0 < |Im| <= 1e-9 |lambda|). lambda = 0 needs a singular K: on a body
    whose every mass reaches the seat through springs (k > 0 is enforced per link) K is positive definite and no root is 0.
    Caveat: model_from_dict accepts a mass with no link (exact zero roots, dropped here, kept as f = 0, zeta = NaN rows by the
    mutant) and parts not linked to the seat (roots ~1e-15, kept by both); such bodies have no static equilibrium and should
    be refused (reported to the coordinator).'

- module: frf
  function: natural_frequencies
  mutant: seatvib.frf.x_natural_frequencies__mutmut_8
  original: keep = lam.imag > -1e-9 * np.abs(lam)
  mutated: keep = lam.imag >= -1e-9 * np.abs(lam)
  reason: 'as modes (seatvib.frf.x_modes__mutmut_23): the two differ only for a root with Im lambda = -1e-9 |lambda| exactly,
    i.e. lambda = 0 (a singular K, impossible when every mass reaches the seat through springs with k > 0) or a complex pair
    with damping ratio within 5e-19 of 1 (not representable in double precision; LAPACK gives real roots Im = +0.0). Caveat as
    for modes: model_from_dict accepts a mass with no link, whose exact zero roots tell them apart.'

- module: frf
  function: modes
  mutant: seatvib.frf.x_modes__mutmut_45
  original: real = abs(lam_r.imag) <= 1e-9 * abs(lam_r)
  mutated: real = abs(lam_r.imag) < 1e-9 * abs(lam_r)
  reason: 'differs only for |Im lambda| = 1e-9 |lambda| exactly among the kept roots. lambda = 0 is not kept (keep is False
    for it); a nonzero real root has Im exactly +0.0 from LAPACK (0 < 1e-9 |lambda| holds for both); a complex pair with
    |Im| = 1e-9 |lambda| needs a damping ratio within 5e-19 of 1, below double precision (none in a scan of 20 000
    near-critical one-mass bodies).'

- module: frf
  function: modes
  mutant: seatvib.frf.x_modes__mutmut_66
  original: '"damped_frequency_hz": 0.0 if real else lam_r.imag / (2 * np.pi),'
  mutated: '"damped_frequency_hz": 0.0 if (real) and False else lam_r.imag / (2 * np.pi),'
  reason: 'for a root classed real (|Im| <= 1e-9 |lambda|) the mutant reports Im lambda / 2 pi instead of 0.0. LAPACK (dgeev)
    returns every real eigenvalue with Im exactly +0.0, so this is 0.0 as well; a complex pair with 0 < |Im| <= 1e-9
    |lambda| would need a damping ratio within 5e-19 of 1 (not representable; none in a scan of 20 000 near-critical
    one-mass bodies).'

- module: frf
  function: modes
  mutant: seatvib.frf.x_modes__mutmut_92
  original: df = pd.DataFrame(rows).sort_values("natural_frequency_hz", kind="stable").reset_index(drop=True)
  mutated: df = pd.DataFrame(rows).sort_values("natural_frequency_hz", kind=None).reset_index(drop=True)
  reason: 'quicksort instead of a stable sort changes only the order of rows with bitwise-equal natural_frequency_hz, i.e.
    exactly repeated roots (identical uncoupled segments). Their order is not defined by the original either: it is the order
    eigen() returns, from LAPACK and an unstable np.argsort (ties keep no meaningful order, e.g. m14, m8, m12 ... for 17
    identical segments), and the eigenvectors of a repeated root are any basis of its eigenspace. The rows arrive nearly
    sorted (eigen sorts by |lambda| + 1e-9 Im), and NumPy''s quicksort left 2000 sorted arrays with ties in their order.'

- module: frf
  function: modes
  mutant: seatvib.frf.x_modes__mutmut_94
  original: df = pd.DataFrame(rows).sort_values("natural_frequency_hz", kind="stable").reset_index(drop=True)
  mutated: df = pd.DataFrame(rows).sort_values("natural_frequency_hz", ).reset_index(drop=True)
  reason: 'pandas'' default kind is quicksort: as seatvib.frf.x_modes__mutmut_92, only the order of rows with bitwise-equal
    natural frequency (exactly repeated roots) can change, an order the original leaves to LAPACK and an unstable argsort in
    eigen().'
# --- sampled runs: vehicle, roads, comfort
- module: vehicle
  function: _record_buffer
  mutant: seatvib.vehicle.x__record_buffer__mutmut_7
  original: R[:, nx:nx + 8] = 0.0
  mutated: R[:, nx:nx + 9] = 0.0
  reason: the extra zeroed column nx + 8 is the first road-height column, overwritten by U on the next line
    (R[:, nx + 8:nx + 12] = U), so the buffer returned is the same.

- module: vehicle
  function: _run_numba
  mutant: seatvib.vehicle.x__run_numba__mutmut_23
  original: peak, lift_w, hits = np.zeros(4), np.zeros(4, dtype=np.int64), np.zeros(8, dtype=np.bool_)
  mutated: peak, lift_w, hits = np.zeros(4), np.zeros(4, dtype=np.int64), np.zeros(8, dtype=None)
  reason: the compiled kernel only writes True into hits (stored as 1.0 in a float array) and never reads it,
    and VehicleSystem._result converts the jounce / rebound flags with np.asarray(..., dtype=bool), so every
    SimResult (flags, bumpstop_hit, summary) is the same.

- module: vehicle
  function: _run_numpy
  mutant: seatvib.vehicle.x__run_numpy__mutmut_76
  original: out.append(system._records_numpy(X, R[b, :, nx:nx + 8] if nonlinear else None, U[b], Uv[b], nonlinear))
  mutated: out.append(system._records_numpy(X, R[b, :, nx:nx + 8] if (nonlinear) and False else None, U[b], Uv[b], nonlinear))
  reason: with G = None, _records_numpy recomputes the nonlinear forces as _contact(X, U, Uv, True)[0] from the
    same states, road heights and rates the step loop used for R[:, k, nx:nx + 8] (element-wise operations in
    the same order, so the same bits; checked on a class G ride with lift-offs and stop contacts), and the
    records are identical.

- module: vehicle
  function: VehicleSystem._static
  mutant: seatvib.vehicle.xǁVehicleSystemǁ_static__mutmut_22
  original: extra = susp - kerb_susp if self.occupant is not None else np.zeros(4)
  mutated: extra = susp - kerb_susp if (self.occupant is not None) or True else np.zeros(4)
  reason: without an occupant the full system is the vehicle block (nd = nv, the same K and M), so q and
    kerb_q are the same solve of the same matrices and susp - kerb_susp is exactly zero, as np.zeros(4).

- module: roads
  function: iri_table
  mutant: seatvib.roads.x_iri_table__mutmut_12
  original: columns=IRI_TABLE_COLUMNS)
  mutated: )
  reason: the dict passed to pd.DataFrame has exactly the keys of IRI_TABLE_COLUMNS in that order, and pandas keeps
    a dict's key order, so the table has the same columns in the same order.

- module: roads
  function: iri_table
  mutant: seatvib.roads.x_iri_table__mutmut_27
  original: '"partial_segment": ~np.asarray(full, bool), "iri_m_per_km": result.iri_m_per_km},'
  mutated: '"partial_segment": ~np.asarray(full, None), "iri_m_per_km": result.iri_m_per_km},'
  reason: full is boolean (iri's seg_full is a comparison result, the fallback np.ones(..., bool); IRIResult documents
    seg_full as True / False per segment), and np.asarray of a boolean array or list with dtype None keeps dtype bool,
    so ~ gives the same column.

- module: roads
  function: iri_table
  mutant: seatvib.roads.x_iri_table__mutmut_6
  original: full = result.seg_full if result.seg_full is not None else np.ones(result.iri_m_per_km.size, bool)
  mutated: full = result.seg_full if result.seg_full is not None else np.ones(result.iri_m_per_km.size, None)
  reason: the fallback is used only through np.asarray(full, bool) two lines down, which turns the float ones into
    True, the same as the boolean ones.

- module: roads
  function: read_profile
  mutant: seatvib.roads.x_read_profile__mutmut_36
  original: line = raw.split("#", 1)[0].strip()
  mutated: line = raw.split("#", 2)[0].strip()
  reason: the text before the first '#' is the first element of str.split('#', maxsplit) for any maxsplit >= 1.

- module: roads
  function: welch_dof
  mutant: seatvib.roads.x_welch_dof__mutmut_48
  original: acc += (1.0 - m / k) * rho * rho
  mutated: acc = (1.0 - m / k) * rho * rho
  reason: 'the step of 50 % overlap is nperseg - nperseg // 2 >= nperseg / 2, so at m = 2 the shift is >= nperseg and the
    loop breaks: the line runs at most once (m = 1), from acc = 0.0, and 0.0 + x == x.'

- module: comfort
  function: _digital_eval
  mutant: seatvib.comfort.x__digital_eval__mutmut_10
  original: zz = np.exp(2j * np.pi * np.asarray(f_hz, dtype=float) / fs)
  mutated: zz = np.exp(2j * np.pi * np.asarray(f_hz, ) / fs)
  reason: its only caller, _matched_section, passes np.array([f_ref_hz]) with the float f_ref_hz 25.0 f1 or 0.0, an
    array that is already float64, so np.asarray without dtype returns the same array.

- module: comfort
  function: _digital_eval
  mutant: seatvib.comfort.x__digital_eval__mutmut_30
  original: den = np.prod(zz[:, None] - p[None, :], axis=1) if p.size else np.ones_like(zz)
  mutated: den = np.prod(zz[:, None] - p[None, :], axis=1) if p.size else np.ones_like(None)
  reason: the else branch is never taken; _matched_section is called for the high-pass and the upward-step biquads,
    whose denominators [1, w/q, w^2] have two poles, so p.size is 2.

- module: comfort
  function: evaluate_record
  mutant: seatvib.comfort.x_evaluate_record__mutmut_318
  original: df = pd.DataFrame(rows, columns=RECORD_TABLE_COLUMNS)
  mutated: df = pd.DataFrame(rows, )
  reason: every row starts as dict.fromkeys(RECORD_TABLE_COLUMNS) (_empty_row) and is only updated with keys of that
    list (rows is never empty, the combined row is always there), so the dicts' key order is RECORD_TABLE_COLUMNS and
    pandas builds the same columns in the same order.

- module: comfort
  function: third_octave_nominal_hz
  mutant: seatvib.comfort.x_third_octave_nominal_hz__mutmut_30
  original: return out.reshape(b.shape).item() if b.ndim == 0 else out.reshape(b.shape)
  mutated: return out.reshape(None).item() if b.ndim == 0 else out.reshape(b.shape)
  reason: for a 0-d band out holds one value; ndarray.reshape(None) returns it unchanged and .item() gives the same
    float as after reshape(()).

- module: fit
  function: _endpoints
  mutant: seatvib.fit.x__endpoints__mutmut_15
  original: feas = is_physical(merit.pmap.model, theta, constraints, bounds) & np.all(np.isfinite(J[:, [i for i, k in
    enumerate(RESPONSES) if k in merit.res.data.values]]), axis=1)
  mutated: feas = is_physical(merit.pmap.model, theta, constraints, None) & np.all(np.isfinite(J[:, [i for i, k in enumerate(RESPONSES)
    if k in merit.res.data.values]]), axis=1)
  reason: every end point is ParamMap(u), which lies within the bounds by construction (sin map of each k, c coordinate
    onto [lo, hi]; masses projected into their ranges); is_physical's own bound check, tolerant by 1e-12, cannot fail
    on them.
- module: fit
  function: _search
  mutant: seatvib.fit.x__search__mutmut_101
  original: jump = (rng.uniform(size=len(kids)) < 0.5)[:, None]
  mutated: jump = (rng.uniform(size=len(kids)) <= 0.5)[:, None]
  reason: u < 0.5 and u <= 0.5 differ only for a uniform draw of exactly 0.5 (probability 2**-53 per child); the same
    children otherwise.
- module: fit
  function: _search
  mutant: seatvib.fit.x__search__mutmut_62
  original: istall = np.zeros(n_isl, dtype=int)
  mutated: istall = np.zeros(n_isl, dtype=None)
  reason: 'a float array of stall counts: adding 1 and comparing with stall_rounds give the same decisions as integers
    (counts far below 2**53).'
- module: fit
  function: body_summary
  mutant: seatvib.fit.x_body_summary__mutmut_57
  original: m = np.einsum("nii->ni", M)
  mutated: m = np.einsum("NII->NI", M)
  reason: 'einsum subscripts are labels: ''NII->NI'' is the same diagonal extraction as ''nii->ni''.'
- module: fit
  function: lm_batched
  mutant: seatvib.fit.x_lm_batched__mutmut_36
  original: n_iter = np.zeros(S, dtype=int)
  mutated: n_iter = np.zeros(S, dtype=None)
  reason: 'a float array of iteration counts: += 1 and the callers'' int(n_iter.sum()) are exact for counts far below
    2**53; nothing indexes with it.'
- module: fit
  function: pareto_front
  mutant: seatvib.fit.x_pareto_front__mutmut_54
  original: ("n_gen", n_gen), seed=seed, verbose=False)
  mutated: ("n_gen", n_gen), seed=seed, verbose=None)
  reason: 'pymoo only tests verbose for truth (Display(verbose=...), if self.verbose): None and False behave alike.'
- module: fit
  function: read_measured
  mutant: seatvib.fit.x_read_measured__mutmut_64
  original: near = [k for k in known if k.lower() == c.lower().replace(" ", "_")] or difflib.get_close_matches(c, known,
    1, 0.8)
  mutated: near = [k for k in known if k.lower() == c.lower().replace(" ", "_")] or difflib.get_close_matches(c, known,
    2, 0.8)
  reason: 'only near[0] is used, and difflib.get_close_matches returns its matches best first: asking for 2 gives the
    same first one.'
- module: fit
  function: Ensemble.identifiable
  mutant: seatvib.fit.xǁEnsembleǁidentifiable__mutmut_36
  original: b = prior[col].to_numpy(float) if col in prior else np.full(1, np.nan)
  mutated: b = prior[col].to_numpy(float) if col in prior else np.full(None, np.nan)
  reason: 'unreachable: the prior and posterior tables have the same columns (the parameters and the same body_summary
    of each), so col in prior always holds.'
- module: effects
  function: _bind_visceral
  mutant: seatvib.effects.x__bind_visceral__mutmut_127
  original: th0 = fmap(Mapped(np.asarray(base.defaults, dtype=float)[None]), eff.start[None]).theta[0]
  mutated: th0 = fmap(Mapped(np.asarray(base.defaults, dtype=None)[None]), eff.start[None]).theta[0]
  reason: base.defaults is already a float array; np.asarray(..., dtype=None) returns the same values.
- module: effects
  function: _bind_visceral
  mutant: seatvib.effects.x__bind_visceral__mutmut_129
  original: th0 = fmap(Mapped(np.asarray(base.defaults, dtype=float)[None]), eff.start[None]).theta[0]
  mutated: th0 = fmap(Mapped(np.asarray(base.defaults, )[None]), eff.start[None]).theta[0]
  reason: base.defaults is already a float array; np.asarray without dtype returns the same values.
- module: effects
  function: _bind_visceral
  mutant: seatvib.effects.x__bind_visceral__mutmut_39
  original: '[{"name": "m_v", "label": "Viscera", "value": 1.0, "unit": "kg", "source": "effect parameter"}],'
  mutated: '[{"name": "m_v", "label": "Viscera", "value": 2.0, "unit": "kg", "source": "effect parameter"}],'
  reason: 'a value of the extended model''s template only: model.with_values(th0) two statements later replaces every
    value (m_v from the body at the effect''s start values).'
- module: effects
  function: _bind_visceral
  mutant: seatvib.effects.x__bind_visceral__mutmut_66
  original: '[_link(host, "m_v", "k_v", "c_v", 3000.0, 50.0)],'
  mutated: '[_link(host, "m_v", "k_v", "c_v", 3001.0, 50.0)],'
  reason: 'a value of the extended model''s template only: model.with_values(th0) two statements later replaces every
    value (k_v from the effect''s start frequency).'
- module: effects
  function: _bind_visceral
  mutant: seatvib.effects.x__bind_visceral__mutmut_67
  original: '[_link(host, "m_v", "k_v", "c_v", 3000.0, 50.0)],'
  mutated: '[_link(host, "m_v", "k_v", "c_v", 3000.0, 51.0)],'
  reason: 'a value of the extended model''s template only: model.with_values(th0) two statements later replaces every
    value (c_v from the effect''s start damping ratio).'

- module: fit
  function: _search
  mutant: seatvib.fit.x__search__mutmut_270
  original: src = order[rng.integers(0, max(1, len(g) // 4), size=n_r)]
  mutated: src = order[rng.integers(0, max(1, len(g) / 4), size=n_r)]
  reason: 'Generator.integers truncates a float high to an integer before drawing: integers(0, 1.25), integers(0, 2.5)
    and integers(0, 3.0) give the same values and leave the stream in the same state as integers(0, 1), (0, 2) and (0, 3)
    (checked, numpy 2), and floor(len(g) / 4) = len(g) // 4 for every island size.'

- module: roads
  function: iri
  mutant: seatvib.roads.x_iri__mutmut_30
  original: n_seg = max(1, int(math.ceil((x1 - x0) / seg - 1e-9)))
  mutated: n_seg = max(2, int(math.ceil((x1 - x0) / seg - 1e-9)))
  reason: 'equivalent for every profile of fewer than 2.5e8 samples. The two differ only when the original gives one
    segment (L = x1 - x0 <= seg (1 + 1e-9)); the second segment the mutant adds then gets a step only if a step''s base
    centre lies at or beyond x0 + seg (1 - 1e-9), but the last base centre is x1 - dx/2 (rectified_slope), so that needs
    dx/2 <= 2e-9 seg, i.e. L / dx >= 2.5e8 samples; otherwise its count is 0 and keep = counts > 0 drops it, leaving every
    output as the original''s. Not equivalent for every input, then: a profile of 2.5e8 samples (2 GB) exactly one
    segment long would tell them apart, far beyond any road iri is run on.'

# fit, seed-5 sample (first half)
- module: fit
  function: _slsqp_polish
  mutant: seatvib.fit.x__slsqp_polish__mutmut_10
  original: s0 = np.clip(_s_of_u(u[None])[0][0], 0.0, 1.0)
  mutated: s0 = np.clip(_s_of_u(u[None])[0][0], None, 1.0)
  reason: 's = (1 + sin u) / 2 and np.sin never returns below -1 in floating point, so s >= 0 exactly and the lower clip at
    0 never acts; None (no lower clip) gives the same s0.'

# fit, seed-5 sample (second half)
- module: fit
  function: Ensemble.identifiable
  mutant: seatvib.fit.xǁEnsembleǁidentifiable__mutmut_40
  original: b = prior[col].to_numpy(float) if col in prior else np.full(1, np.nan)
  mutated: b = prior[col].to_numpy(float) if col in prior else np.full(2, np.nan)
  reason: 'the stand-in for a quantity without a prior column is all nan, and the next statement keeps only the finite positive
    values of b: with one nan or two, b is empty (n_prior 0, prior_width_ln nan, ratio nan, not pinned).'

- module: fit
  function: _Merit._in_s
  mutant: seatvib.fit.xǁ_Meritǁ_in_s__mutmut_19
  original: if self.kind in ("J1", "J2", "J3") else None, method=self.method)
  mutated: if self.kind in ("j1", "J2", "J3") else None, method=self.method)
  reason: 'for kind ''J1'' terms is asked for every response of the data instead of STHT alone, and only parts[0] (STHT) is
    used. The kernel accumulates each response''s J, gradient and Hessian separately from the same FRF solve (use[k] only
    skips response k), and the numpy path forms the STHT residuals alike whatever else is asked for, so parts[0] is bit-identical
    (checked, kernel and numpy, abs and log scale); without STHT in the data both raise KeyError 0. The kind ''j1'' is no
    merit kind: both raise the same ''unknown merit kind'' ValueError. Only the cost changes.'

- module: fit
  function: _Residuals.__init__
  mutant: seatvib.fit.xǁ_Residualsǁ__init____mutmut_1
  original: 'def __init__(self, model: LumpedModel, data: MeasuredData, scale: str = "abs", keys=RESPONSES):'
  mutated: 'def __init__(self, model: LumpedModel, data: MeasuredData, scale: str = "XXabsXX", keys=RESPONSES):'
  reason: scale is only ever read as self.scale == 'log' (terms and __call__); every other string, 'XXabsXX' as well as 'abs',
    gives the residuals model - data. Nothing else reads the attribute.

- module: fit
  function: _Residuals.terms
  mutant: seatvib.fit.xǁ_Residualsǁterms__mutmut_110
  original: Jo = np.empty((S, 3))
  mutated: Jo = np.empty((S, 4))
  reason: 'the kernel writes J[s, k] for k in range(3) only (its loops do not use J''s shape; numba types the array by dtype
    and rank) and terms returns Jo[:, i] for i < 3: the fourth column is allocated, never written and never read.'

- module: fit
  function: _search
  mutant: seatvib.fit.x__search__mutmut_383
  original: feasible = np.ones(top.size, dtype=bool)
  mutated: feasible = np.ones(top.size, dtype=None)
  reason: the flags are only read as `not ok` in the loop below; float ones are as true as boolean ones.

- module: fit
  function: _u_of_s
  mutant: seatvib.fit.x__u_of_s__mutmut_12
  original: return np.arcsin(np.clip(2.0 * np.asarray(s, dtype=float) - 1.0, -1.0, 1.0))
  mutated: return np.arcsin(np.clip(2.0 * np.asarray(s, dtype=None) - 1.0, -1.0, 1.0))
  reason: 2.0 * s is float64 for float, integer and boolean s alike, with the same values, so the cast before it changes nothing.

- module: fit
  function: is_physical
  mutant: seatvib.fit.x_is_physical__mutmut_35
  original: lam = eigen(model, theta[idx], vectors=False).lam
  mutated: lam = eigen(model, theta[idx], vectors=None).lam
  reason: seatvib.frf.eigen tests `if not vectors`; None takes the eigenvalues-only branch as False does, the same eigenvalues.

- module: fit
  function: Ensemble.identifiable
  mutant: seatvib.fit.xǁEnsembleǁidentifiable__mutmut_25
  original: prior = pd.concat([pd.DataFrame(self.prior_draws, columns=self.param_names), self.derived("prior")], axis=1)
  mutated: prior = pd.concat([pd.DataFrame(self.prior_draws, columns=self.param_names), self.derived("XXpriorXX")], axis=1)
  reason: Ensemble.derived takes the prior draws for any which other than 'posterior', so derived('XXpriorXX') is derived('prior').

- module: fit
  function: Ensemble.identifiable
  mutant: seatvib.fit.xǁEnsembleǁidentifiable__mutmut_34
  original: b = prior[col].to_numpy(float) if col in prior else np.full(1, np.nan)
  mutated: b = prior[col].to_numpy(None) if col in prior else np.full(1, np.nan)
  reason: the columns are float64 (parameter draws and body_summary values), so to_numpy(None) returns the same float64 array.

- module: fit
  function: PhysicalConstraints.violations
  mutant: seatvib.fit.xǁPhysicalConstraintsǁviolations__mutmut_211
  original: c = np.full((S, 0), -1.0)
  mutated: c = np.full((S, 0), -2.0)
  reason: the array has no columns, so its fill value is never stored or read; the result is the same empty (S, 0) array.
