  ! Solves M z = b in place for the symmetric positive-definite m x m mass matrix, stored with
  ! row k of M in a(:, k) (lower triangle read, overwritten by its L^T L factor; b overwritten
  ! by z), eliminating from the last row up over the structural pattern start/cols (row k's
  ! columns below the diagonal are cols(start(k):start(k + 1) - 1), fill included): no fill
  ! for the inertia matrix of a tree. The same operations in the same order as the C code's
  ! poincare_ltl_solve. info = 0, or 1 when a pivot is not a positive finite number (a then
  ! holds partial factors and must be evaluated again for another method).
  subroutine poincare_ltl_solve(m, start, cols, a, b, info)
    integer, intent(in) :: m, start(m + 1), cols(*)
    real(dp), intent(inout) :: a(m, m), b(m)
    integer, intent(out) :: info
    integer :: k, r, c, i
    real(dp) :: d, lki, s
    info = 0
    do k = m, 1, -1
      d = a(k, k)
      if (.not. (d > 0.0_dp) .or. .not. ieee_is_finite(d)) then
        info = 1
        return
      end if
      d = sqrt(d)
      a(k, k) = d
      do r = start(k), start(k + 1) - 1
        a(cols(r), k) = a(cols(r), k) / d
      end do
      do r = start(k), start(k + 1) - 1
        i = cols(r)
        lki = a(i, k)
        a(i, i) = a(i, i) - lki * lki
        do c = r + 1, start(k + 1) - 1
          a(cols(c), i) = a(cols(c), i) - lki * a(cols(c), k)
        end do
      end do
    end do
    do k = m, 1, -1
      s = b(k) / a(k, k)
      b(k) = s
      do r = start(k), start(k + 1) - 1
        b(cols(r)) = b(cols(r)) - a(cols(r), k) * s
      end do
    end do
    do k = 1, m
      s = b(k)
      do r = start(k), start(k + 1) - 1
        s = s - a(cols(r), k) * b(cols(r))
      end do
      b(k) = s / a(k, k)
    end do
  end subroutine poincare_ltl_solve
