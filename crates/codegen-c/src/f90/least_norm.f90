  ! Least-norm solve of D u = b for the cl_m x cl_nu matrix D (row-major in d), by Cholesky of
  ! the Gram matrix, as the C closed loop does: u = D^T (D D^T)^-1 b when cl_m <= cl_nu (the
  ! least-norm solution), u = (D^T D)^-1 D^T b otherwise (the least-squares one).
  !
  ! A pivot of the factorization is the squared length of a row of D (a column when
  ! cl_m > cl_nu) outside the span of the ones before it. D counts as rank deficient when a
  ! pivot is not finite, or not above pivot_rtol times that row's squared length (a row within
  ! a relative 1e-6 of the span of the others), or not above row_rtol**2 times the longest
  ! squared length; info is then the 1-based index of that pivot, else 0.
  subroutine poincare_least_norm(d, b, u, info)
    real(dp), intent(in) :: d(*), b(*)
    real(dp), intent(out) :: u(*)
    integer, intent(out) :: info
    integer, parameter :: n = min(cl_m, cl_nu)
    logical, parameter :: wide = cl_m <= cl_nu
    real(dp) :: g(max(n, 1), max(n, 1)), w(max(n, 1)), gmax, s, piv
    integer :: i, j, k
    info = 0
    ! g = D D^T (wide) or D^T D (tall), lower triangle; w = b (wide) or D^T b (tall).
    do i = 1, n
      do j = 1, i
        s = 0.0_dp
        if (wide) then
          do k = 1, cl_nu
            s = s + d((i - 1) * cl_nu + k) * d((j - 1) * cl_nu + k)
          end do
        else
          do k = 1, cl_m
            s = s + d((k - 1) * cl_nu + i) * d((k - 1) * cl_nu + j)
          end do
        end if
        g(i, j) = s
      end do
      if (wide) then
        w(i) = b(i)
      else
        s = 0.0_dp
        do k = 1, cl_m
          s = s + d((k - 1) * cl_nu + i) * b(k)
        end do
        w(i) = s
      end if
    end do
    gmax = 0.0_dp
    do i = 1, n
      gmax = max(gmax, g(i, i))
    end do
    ! g = L L^T in place (lower triangle).
    do i = 1, n
      piv = g(i, i)
      do k = 1, i - 1
        piv = piv - g(i, k) * g(i, k)
      end do
      if (.not. ieee_is_finite(piv) .or. .not. (piv > pivot_rtol * g(i, i)) &
          .or. .not. (piv > row_rtol * row_rtol * gmax)) then
        info = i
        return
      end if
      piv = sqrt(piv)
      g(i, i) = piv
      do j = i + 1, n
        s = g(j, i)
        do k = 1, i - 1
          s = s - g(j, k) * g(i, k)
        end do
        g(j, i) = s / piv
      end do
    end do
    ! w = g^-1 w: forward then backward substitution.
    do i = 1, n
      do k = 1, i - 1
        w(i) = w(i) - g(i, k) * w(k)
      end do
      w(i) = w(i) / g(i, i)
    end do
    do i = n, 1, -1
      do k = i + 1, n
        w(i) = w(i) - g(k, i) * w(k)
      end do
      w(i) = w(i) / g(i, i)
    end do
    if (wide) then
      do j = 1, cl_nu
        s = 0.0_dp
        do i = 1, cl_m
          s = s + d((i - 1) * cl_nu + j) * w(i)
        end do
        u(j) = s
      end do
    else
      u(1:cl_nu) = w(1:cl_nu)
    end if
  end subroutine poincare_least_norm
