  ! Numeric helpers with the semantics of the poincare expression engine.
  pure function poincare_sign(x) result(r)
    real(dp), intent(in) :: x
    real(dp) :: r
    if (x > 0.0_dp) then
      r = 1.0_dp
    else if (x < 0.0_dp) then
      r = -1.0_dp
    else if (x == 0.0_dp) then
      r = 0.0_dp
    else
      r = x
    end if
  end function poincare_sign

  ! x**n by binary powering from the lowest bit, then a reciprocal for n < 0.
  pure function poincare_powi(x, n) result(r)
    real(dp), intent(in) :: x
    integer, intent(in) :: n
    real(dp) :: r, p
    integer :: bits
    bits = abs(n)
    p = x
    r = 1.0_dp
    do
      if (iand(bits, 1) /= 0) r = r * p
      bits = ishft(bits, -1)
      if (bits == 0) exit
      p = p * p
    end do
    if (n < 0) r = 1.0_dp / r
  end function poincare_powi

  ! b**e: integer exponents up to 64 by poincare_powi, 1/2 by sqrt, otherwise **.
  pure function poincare_pow(b, e) result(r)
    real(dp), intent(in) :: b, e
    real(dp) :: r
    if (e == aint(e) .and. abs(e) <= 64.0_dp) then
      r = poincare_powi(b, int(e))
    else if (e == 0.5_dp) then
      r = sqrt(b)
    else
      r = b**e
    end if
  end function poincare_pow

  ! Solves A z = b in place (m x m, A(i, j) row i column j) by Gaussian elimination with
  ! partial pivoting; info = 0, or 1 for a zero or non-finite pivot.
  subroutine poincare_lu_solve(m, a, b, info)
    integer, intent(in) :: m
    real(dp), intent(inout) :: a(m, m), b(m)
    integer, intent(out) :: info
    integer :: i, k, piv
    real(dp) :: best, l, tmp(m), tb
    info = 0
    do k = 1, m
      piv = k
      best = abs(a(k, k))
      do i = k + 1, m
        if (abs(a(i, k)) > best) then
          best = abs(a(i, k))
          piv = i
        end if
      end do
      if (.not. (best > 0.0_dp) .or. .not. ieee_is_finite(best)) then
        info = 1
        return
      end if
      if (piv /= k) then
        tmp = a(k, :)
        a(k, :) = a(piv, :)
        a(piv, :) = tmp
        tb = b(k)
        b(k) = b(piv)
        b(piv) = tb
      end if
      do i = k + 1, m
        l = a(i, k) / a(k, k)
        a(i, k) = l
        a(i, k + 1:m) = a(i, k + 1:m) - l * a(k, k + 1:m)
        b(i) = b(i) - l * b(k)
      end do
    end do
    do i = m, 1, -1
      b(i) = (b(i) - sum(a(i, i + 1:m) * b(i + 1:m))) / a(i, i)
    end do
  end subroutine poincare_lu_solve
